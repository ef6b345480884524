#pragma once
// Person proposals for small people (surveillance views such as OpenCV's vtest.avi, where a
// person is 50–100 px tall and the detector's 224×224 letterbox of the whole frame shrinks
// them below what it can find).
//
// Foreground = MOG2 background subtraction (cv::createBackgroundSubtractorMOG2; shadows, which
// it marks 127, are dropped) OR optical-flow magnitude above `flow_threshold` px/frame; then
// opening + closing, connected components, boxes of at least `min_area_fraction` of the frame,
// merged when they overlap. Each box becomes a square crop `crop_scale` × its longer side
// (at least `min_crop_side` px), centred on the box, clipped to the frame: the detector
// letterboxes that crop to 224×224 on its own, so a 60 px person fills a quarter of its input.
//
//   PersonProposer prop;
//   for (frame ...) { auto crops = prop.propose(frame.image, &flow); ... }
// The background model needs a few frames: the first `warmup_frames` calls use the flow only.
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "oad2d/vision/optical_flow.hpp"

namespace cv {
class BackgroundSubtractorMOG2;
}

namespace oad2d::vision {

struct PersonProposalOptions {
  int history = 200;
  double var_threshold = 16.0;
  bool detect_shadows = true;
  int warmup_frames = 5;
  float flow_threshold = 1.0f;       // px / frame
  float min_area_fraction = 0.0008f; // of the frame area
  float max_height_fraction = 0.6f;  // taller blobs are not small people: skip
  float crop_scale = 2.2f;
  int min_crop_side = 128;
  int max_proposals = 12;
  int morph_kernel = 5;
};

class PersonProposer {
 public:
  explicit PersonProposer(const PersonProposalOptions& options = {});
  ~PersonProposer();

  // Updates the background model with `bgr` and returns crop rectangles (pixels, inside the
  // frame), largest blob first. `flow` may be null or empty.
  std::vector<cv::Rect> propose(const cv::Mat& bgr, const FlowField* flow);
  // The last foreground mask (CV_8UC1, 0/255), for overlays and tests.
  const cv::Mat& foreground() const { return foreground_; }

 private:
  PersonProposalOptions options_;
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog_;
  cv::Mat foreground_;
  int frames_ = 0;
};

// Boxes of the connected components of a 0/255 mask with at least `min_area` pixels,
// overlapping ones merged; largest first.
std::vector<cv::Rect> mask_blobs(const cv::Mat& mask, int min_area);
// The square crop around `box` described above, clipped to `frame`.
cv::Rect proposal_crop(const cv::Rect& box, cv::Size frame, float crop_scale, int min_side);

}  // namespace oad2d::vision
