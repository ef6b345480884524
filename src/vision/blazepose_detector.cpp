// BlazePose detector post-processing (SSD anchors, box decoding, weighted NMS, letterbox
// removal); the model itself runs in blazepose_detector_model.cpp.
#include "oad2d/vision/blazepose_detector.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "oad2d/core/error.hpp"

namespace oad2d::vision {
namespace {

// Linear interpolation of the anchor scale over the layers (SsdAnchorsCalculator).
float anchor_scale(float min_scale, float max_scale, int stride_index, int num_strides) {
  if (num_strides == 1) return (min_scale + max_scale) * 0.5f;
  return min_scale + (max_scale - min_scale) * 1.0f * stride_index / (num_strides - 1.0f);
}

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

}  // namespace

std::vector<Anchor> ssd_anchors(const SsdAnchorOptions& o) {
  if (o.num_layers <= 0 || static_cast<int>(o.strides.size()) != o.num_layers)
    throw UsageError("ssd_anchors: need one stride per layer");
  if (o.input_width <= 0 || o.input_height <= 0) throw UsageError("ssd_anchors: bad input size");
  std::vector<Anchor> anchors;
  int layer = 0;
  while (layer < o.num_layers) {
    // Consecutive layers with the same stride share a feature map.
    std::vector<float> scales, ratios;
    int last = layer;
    while (last < static_cast<int>(o.strides.size()) && o.strides[last] == o.strides[layer]) {
      const float scale = anchor_scale(o.min_scale, o.max_scale, last, o.num_layers);
      if (last == 0 && o.reduce_boxes_in_lowest_layer) {
        ratios.insert(ratios.end(), {1.0f, 2.0f, 0.5f});
        scales.insert(scales.end(), {0.1f, scale, scale});
      } else {
        for (float r : o.aspect_ratios) {
          ratios.push_back(r);
          scales.push_back(scale);
        }
        if (o.interpolated_scale_aspect_ratio > 0.0f) {
          const float next = last == o.num_layers - 1
                                 ? 1.0f
                                 : anchor_scale(o.min_scale, o.max_scale, last + 1, o.num_layers);
          scales.push_back(std::sqrt(scale * next));
          ratios.push_back(o.interpolated_scale_aspect_ratio);
        }
      }
      ++last;
    }
    const int stride = o.strides[layer];
    if (stride <= 0) throw UsageError("ssd_anchors: strides must be > 0");
    const int fm_h = static_cast<int>(std::ceil(1.0f * o.input_height / stride));
    const int fm_w = static_cast<int>(std::ceil(1.0f * o.input_width / stride));
    for (int y = 0; y < fm_h; ++y)
      for (int x = 0; x < fm_w; ++x)
        for (std::size_t k = 0; k < scales.size(); ++k) {
          Anchor a;
          a.x_center = (x + o.anchor_offset_x) / fm_w;
          a.y_center = (y + o.anchor_offset_y) / fm_h;
          if (!o.fixed_anchor_size) {
            const float r = std::sqrt(ratios[k]);
            a.w = scales[k] * r;
            a.h = scales[k] / r;
          }
          anchors.push_back(a);
        }
    layer = last;
  }
  return anchors;
}

std::vector<Detection> decode_detections(const float* raw_boxes, const float* raw_scores,
                                         const std::vector<Anchor>& anchors,
                                         const DetectionDecodeOptions& o) {
  if (static_cast<int>(anchors.size()) != o.num_boxes)
    throw Error("decode_detections: " + std::to_string(anchors.size()) + " anchors for " +
                std::to_string(o.num_boxes) + " boxes");
  const int needed = o.keypoint_coord_offset + o.num_keypoints * o.num_values_per_keypoint;
  if (o.num_coords < 4 + o.box_coord_offset || o.num_coords < needed)
    throw UsageError("decode_detections: num_coords too small for the box and keypoints");
  std::vector<Detection> out;
  for (int i = 0; i < o.num_boxes; ++i) {
    float score = raw_scores[i];
    if (o.sigmoid_score) {
      if (o.score_clipping_thresh > 0)
        score = std::clamp(score, -o.score_clipping_thresh, o.score_clipping_thresh);
      score = sigmoid(score);
    }
    if (!(score >= o.min_score_thresh)) continue;
    const float* r = raw_boxes + static_cast<std::size_t>(i) * o.num_coords;
    const Anchor& a = anchors[i];
    const float* b = r + o.box_coord_offset;
    float xc = o.reverse_output_order ? b[0] : b[1];
    float yc = o.reverse_output_order ? b[1] : b[0];
    float w = o.reverse_output_order ? b[2] : b[3];
    float h = o.reverse_output_order ? b[3] : b[2];
    xc = xc / o.x_scale * a.w + a.x_center;
    yc = yc / o.y_scale * a.h + a.y_center;
    w = w / o.w_scale * a.w;
    h = h / o.h_scale * a.h;
    if (!(w >= 0 && h >= 0)) continue;  // MediaPipe drops inverted boxes
    Detection d;
    d.xmin = xc - w / 2;
    d.ymin = yc - h / 2;
    d.width = w;
    d.height = h;
    d.score = score;
    for (int k = 0; k < o.num_keypoints; ++k) {
      const float* kp = r + o.keypoint_coord_offset + k * o.num_values_per_keypoint;
      const float kx = o.reverse_output_order ? kp[0] : kp[1];
      const float ky = o.reverse_output_order ? kp[1] : kp[0];
      d.keypoints.emplace_back(kx / o.x_scale * a.w + a.x_center, ky / o.y_scale * a.h + a.y_center);
    }
    out.push_back(std::move(d));
  }
  return out;
}

float box_iou(const Detection& a, const Detection& b) {
  const float ix0 = std::max(a.xmin, b.xmin), iy0 = std::max(a.ymin, b.ymin);
  const float ix1 = std::min(a.xmin + a.width, b.xmin + b.width);
  const float iy1 = std::min(a.ymin + a.height, b.ymin + b.height);
  if (ix1 <= ix0 || iy1 <= iy0) return 0.0f;
  const float inter = (ix1 - ix0) * (iy1 - iy0);
  const float uni = a.width * a.height + b.width * b.height - inter;
  return uni > 0 ? inter / uni : 0.0f;
}

std::vector<Detection> weighted_nms(const std::vector<Detection>& detections,
                                    float min_suppression_threshold, int max_detections) {
  std::vector<int> remaining(detections.size());
  std::iota(remaining.begin(), remaining.end(), 0);
  // Stable so that equal scores keep their input order, as MediaPipe's std::sort on
  // (index, score) pairs gives no guarantee here but ours should be reproducible.
  std::stable_sort(remaining.begin(), remaining.end(),
                   [&](int i, int j) { return detections[i].score > detections[j].score; });
  std::vector<Detection> out;
  while (!remaining.empty()) {
    if (max_detections >= 0 && static_cast<int>(out.size()) >= max_detections) break;
    const Detection& best = detections[remaining.front()];
    std::vector<int> group, rest;
    for (int idx : remaining)
      (box_iou(detections[idx], best) > min_suppression_threshold ? group : rest).push_back(idx);
    Detection merged = best;
    // The best box is always in its own group unless it is degenerate (IoU 0 with itself).
    if (!group.empty()) {
      float total = 0, x0 = 0, y0 = 0, x1 = 0, y1 = 0;
      std::vector<cv::Point2f> kps(best.keypoints.size(), cv::Point2f(0, 0));
      for (int idx : group) {
        const Detection& d = detections[idx];
        const float s = d.score;
        total += s;
        x0 += d.xmin * s;
        y0 += d.ymin * s;
        x1 += (d.xmin + d.width) * s;
        y1 += (d.ymin + d.height) * s;
        for (std::size_t k = 0; k < kps.size() && k < d.keypoints.size(); ++k)
          kps[k] += d.keypoints[k] * s;
      }
      merged.xmin = x0 / total;
      merged.ymin = y0 / total;
      merged.width = x1 / total - merged.xmin;
      merged.height = y1 / total - merged.ymin;
      for (std::size_t k = 0; k < kps.size(); ++k) merged.keypoints[k] = kps[k] / total;
    } else {
      rest.erase(std::remove(rest.begin(), rest.end(), remaining.front()), rest.end());
    }
    out.push_back(std::move(merged));
    remaining = std::move(rest);
  }
  return out;
}

LetterboxPadding letterbox_padding(int image_width, int image_height, int out_width,
                                   int out_height) {
  if (image_width <= 0 || image_height <= 0 || out_width <= 0 || out_height <= 0)
    throw UsageError("letterbox_padding: sizes must be positive");
  const float tensor_aspect = static_cast<float>(out_height) / out_width;
  const float roi_aspect = static_cast<float>(image_height) / image_width;
  LetterboxPadding p;
  if (tensor_aspect > roi_aspect) {
    const float v = (1.0f - roi_aspect / tensor_aspect) / 2.0f;
    p.top = p.bottom = v;
  } else {
    const float h = (1.0f - tensor_aspect / roi_aspect) / 2.0f;
    p.left = p.right = h;
  }
  return p;
}

void remove_letterbox(std::vector<Detection>& detections, const LetterboxPadding& p) {
  const float sx = 1.0f - p.left - p.right, sy = 1.0f - p.top - p.bottom;
  for (auto& d : detections) {
    d.xmin = (d.xmin - p.left) / sx;
    d.ymin = (d.ymin - p.top) / sy;
    d.width /= sx;
    d.height /= sy;
    for (auto& k : d.keypoints) k = cv::Point2f((k.x - p.left) / sx, (k.y - p.top) / sy);
  }
}

}  // namespace oad2d::vision
