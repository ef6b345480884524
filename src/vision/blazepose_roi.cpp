// Rotated pose ROIs (see blazepose_roi.hpp).
#include "oad2d/vision/blazepose_roi.hpp"

#include <algorithm>
#include <cmath>

#include "oad2d/core/error.hpp"
#include "oad2d/vision/blazepose_detector.hpp"

namespace oad2d::vision {

bool Roi::valid() const {
  return std::isfinite(x_center) && std::isfinite(y_center) && std::isfinite(rotation) &&
         std::isfinite(width) && std::isfinite(height) && width > 0 && height > 0;
}

float normalize_radians(float angle) {
  const double a = angle;
  return static_cast<float>(a - 2 * M_PI * std::floor((a + M_PI) / (2 * M_PI)));
}

Roi alignment_points_to_roi(cv::Point2f center, cv::Point2f scale_point, int W, int H,
                            float target_angle) {
  if (W <= 0 || H <= 0) throw UsageError("alignment_points_to_roi: image size must be positive");
  const float x0 = center.x * W, y0 = center.y * H;
  const float x1 = scale_point.x * W, y1 = scale_point.y * H;
  const float side = 2.0f * std::hypot(x1 - x0, y1 - y0);
  Roi r;
  r.x_center = center.x;
  r.y_center = center.y;
  r.width = side / W;
  r.height = side / H;
  // Image y points down; flipping it makes the angle counter-clockwise as in maths.
  r.rotation = normalize_radians(target_angle - std::atan2(-(y1 - y0), x1 - x0));
  return r;
}

Roi transform_roi(const Roi& in, int W, int H, float scale_x, float scale_y, bool square_long,
                  float shift_x, float shift_y) {
  Roi r = in;
  float w = r.width, h = r.height;
  if (shift_x != 0 || shift_y != 0) {
    if (r.rotation == 0.0f) {
      r.x_center += w * shift_x;
      r.y_center += h * shift_y;
    } else {
      const float c = std::cos(r.rotation), s = std::sin(r.rotation);
      r.x_center += (W * w * shift_x * c - H * h * shift_y * s) / W;
      r.y_center += (W * w * shift_x * s + H * h * shift_y * c) / H;
    }
  }
  if (square_long) {
    const float side = std::max(w * W, h * H);
    w = side / W;
    h = side / H;
  }
  r.width = w * scale_x;
  r.height = h * scale_y;
  return r;
}

Roi roi_from_alignment_landmarks(cv::Point2f hip_center, cv::Point2f scale_point, int W, int H) {
  return transform_roi(alignment_points_to_roi(hip_center, scale_point, W, H), W, H,
                       kPoseRoiScale, kPoseRoiScale, /*square_long=*/true);
}

Roi roi_from_detection(const Detection& d, int W, int H) {
  if (d.keypoints.size() < 2) throw Error("roi_from_detection: the detection has no keypoints");
  return roi_from_alignment_landmarks(d.keypoints[0], d.keypoints[1], W, H);
}

cv::Point2f roi_to_image(const Roi& roi, cv::Point2f uv, int W, int H) {
  const float x = (uv.x - 0.5f) * roi.width * W, y = (uv.y - 0.5f) * roi.height * H;
  const float c = std::cos(roi.rotation), s = std::sin(roi.rotation);
  return {(c * x - s * y) / W + roi.x_center, (s * x + c * y) / H + roi.y_center};
}

cv::Point2f image_to_roi(const Roi& roi, cv::Point2f p, int W, int H) {
  const float dx = (p.x - roi.x_center) * W, dy = (p.y - roi.y_center) * H;
  const float c = std::cos(roi.rotation), s = std::sin(roi.rotation);
  return {(c * dx + s * dy) / (roi.width * W) + 0.5f, (-s * dx + c * dy) / (roi.height * H) + 0.5f};
}

std::array<cv::Point2f, 4> roi_corners_px(const Roi& roi, int W, int H) {
  std::array<cv::Point2f, 4> out;
  const cv::Point2f uv[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int i = 0; i < 4; ++i) {
    const cv::Point2f p = roi_to_image(roi, uv[i], W, H);
    out[i] = {p.x * W, p.y * H};
  }
  return out;
}

cv::Rect2f roi_bounding_box_px(const Roi& roi, int W, int H) {
  const auto c = roi_corners_px(roi, W, H);
  float x0 = c[0].x, x1 = c[0].x, y0 = c[0].y, y1 = c[0].y;
  for (const auto& p : c) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

float roi_box_iou(const Roi& a, const Roi& b, int W, int H) {
  const cv::Rect2f ra = roi_bounding_box_px(a, W, H), rb = roi_bounding_box_px(b, W, H);
  const float inter = (ra & rb).area();
  const float uni = ra.area() + rb.area() - inter;
  return uni > 0 ? inter / uni : 0.0f;
}

float roi_object_scale_px(const Roi& roi, int W, int H) {
  return (roi.width * W + roi.height * H) / 2.0f;
}

}  // namespace oad2d::vision
