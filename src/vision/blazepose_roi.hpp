#pragma once
// Rotated regions of interest for the BlazePose landmark model (MediaPipe's
// pose_detection_to_roi / pose_landmarks_to_roi subgraphs).
//
// Roi is MediaPipe's NormalizedRect: centre and size normalised by the image width (x) and
// height (y), rotation in radians. In pixels the rectangle has centre (xc·W, yc·H) (corner
// origin, see blazepose_detector.hpp), sides (w·W, h·H), and its x axis points along
// (cos r, sin r) in the image (y down), i.e. a positive rotation turns it clockwise on screen.
// A point (u, v) ∈ [0,1]² of the crop maps to the image as
//     p = centre + R(r) · ((u − ½)·w·W, (v − ½)·h·H)        (LandmarkProjectionCalculator)
//
// From two alignment points — the detector's keypoints 0 (mid-hip) and 1 (full-body scale
// point), or the landmark model's auxiliary landmarks 33 and 34 — MediaPipe builds:
//   AlignmentPointsRectsCalculator   centre = point 0, side = 2·|p1 − p0| (pixels, square),
//                                    rotation = normalize(90° − atan2(−(y1 − y0), x1 − x0))
//   RectTransformationCalculator     scale 1.25 × 1.25, square_long (both subgraphs; values
//                                    from the @mediapipe/pose package's graph)
// so an upright person (point 1 straight above point 0) gets rotation 0.
#include <array>

#include <opencv2/core.hpp>

namespace oad2d::vision {

struct Detection;

struct Roi {
  float x_center = 0, y_center = 0, width = 0, height = 0;  // normalised
  float rotation = 0;                                        // radians

  bool valid() const;  // finite, positive size
};

constexpr float kPoseRoiScale = 1.25f;
constexpr float kPoseRoiTargetAngle = static_cast<float>(M_PI / 2);  // 90°

// Wraps an angle to [−π, π).
float normalize_radians(float angle);

// AlignmentPointsRectsCalculator: both points normalised to an image of W × H pixels.
Roi alignment_points_to_roi(cv::Point2f center, cv::Point2f scale_point, int image_width,
                            int image_height, float target_angle = kPoseRoiTargetAngle);

// RectTransformationCalculator (shift in units of the rect's own size, along its rotated
// axes; square_long makes the side the longer one in pixels before scaling).
Roi transform_roi(const Roi& roi, int image_width, int image_height, float scale_x,
                  float scale_y, bool square_long, float shift_x = 0, float shift_y = 0);

// The full chains used by the pose graph.
Roi roi_from_detection(const Detection& detection, int image_width, int image_height);
Roi roi_from_alignment_landmarks(cv::Point2f hip_center, cv::Point2f scale_point,
                                 int image_width, int image_height);

// Crop point (u, v) ∈ [0,1]² → normalised image point, and back.
cv::Point2f roi_to_image(const Roi& roi, cv::Point2f uv, int image_width, int image_height);
cv::Point2f image_to_roi(const Roi& roi, cv::Point2f p, int image_width, int image_height);

// Corners in image pixels (corner-origin), in crop order (0,0), (1,0), (1,1), (0,1).
std::array<cv::Point2f, 4> roi_corners_px(const Roi& roi, int image_width, int image_height);
// Axis-aligned bounding box of the rotated rectangle, pixels (corner origin).
cv::Rect2f roi_bounding_box_px(const Roi& roi, int image_width, int image_height);
// IoU of the axis-aligned bounding boxes of two ROIs (a cheap overlap for tracking).
float roi_box_iou(const Roi& a, const Roi& b, int image_width, int image_height);
// Side of the ROI in pixels (the mean of its two sides), MediaPipe's smoothing object scale.
float roi_object_scale_px(const Roi& roi, int image_width, int image_height);

}  // namespace oad2d::vision
