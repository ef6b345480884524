// Motion-based person proposals (see person_proposals.hpp).
#include "oad2d/vision/person_proposals.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

namespace oad2d::vision {

PersonProposer::PersonProposer(const PersonProposalOptions& options)
    : options_(options),
      mog_(cv::createBackgroundSubtractorMOG2(options.history, options.var_threshold,
                                              options.detect_shadows)) {}

PersonProposer::~PersonProposer() = default;

std::vector<cv::Rect> mask_blobs(const cv::Mat& mask, int min_area) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<cv::Rect> boxes;
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) < min_area) continue;
    boxes.emplace_back(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                       stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
  }
  // Merge overlapping boxes until none overlap (a person split into torso and legs).
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t i = 0; i < boxes.size() && !merged; ++i)
      for (std::size_t k = i + 1; k < boxes.size(); ++k)
        if ((boxes[i] & boxes[k]).area() > 0) {
          boxes[i] |= boxes[k];
          boxes.erase(boxes.begin() + static_cast<std::ptrdiff_t>(k));
          merged = true;
          break;
        }
  }
  std::sort(boxes.begin(), boxes.end(), [](const cv::Rect& a, const cv::Rect& b) {
    return a.area() > b.area();
  });
  return boxes;
}

cv::Rect proposal_crop(const cv::Rect& box, cv::Size frame, float crop_scale, int min_side) {
  const int side = std::max(min_side, static_cast<int>(std::max(box.width, box.height) * crop_scale));
  const int cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  cv::Rect crop(cx - side / 2, cy - side / 2, side, side);
  // Shift into the frame rather than cut, so that the crop keeps its size where it can.
  crop.x = std::clamp(crop.x, 0, std::max(0, frame.width - side));
  crop.y = std::clamp(crop.y, 0, std::max(0, frame.height - side));
  return crop & cv::Rect(0, 0, frame.width, frame.height);
}

std::vector<cv::Rect> PersonProposer::propose(const cv::Mat& bgr, const FlowField* flow) {
  cv::Mat fg;
  mog_->apply(bgr, fg);
  ++frames_;
  cv::Mat mask = frames_ > options_.warmup_frames ? (fg == 255) : cv::Mat::zeros(bgr.size(), CV_8UC1);
  if (flow && !flow->empty()) {
    cv::Mat mag = flow_magnitude(*flow);
    cv::Mat moving = mag > options_.flow_threshold;
    cv::Mat full = cv::Mat::zeros(bgr.size(), CV_8UC1);
    moving.copyTo(full(flow->roi & cv::Rect(0, 0, bgr.cols, bgr.rows)));
    mask |= full;
  }
  const int k = std::max(1, options_.morph_kernel);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k});
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel);
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel, {-1, -1}, 2);
  foreground_ = mask;

  const int min_area = static_cast<int>(options_.min_area_fraction * bgr.cols * bgr.rows);
  std::vector<cv::Rect> crops;
  for (const cv::Rect& b : mask_blobs(mask, std::max(1, min_area))) {
    if (b.height > options_.max_height_fraction * bgr.rows) continue;
    crops.push_back(proposal_crop(b, bgr.size(), options_.crop_scale, options_.min_crop_side));
    if (static_cast<int>(crops.size()) >= options_.max_proposals) break;
  }
  return crops;
}

}  // namespace oad2d::vision
