#include "oad2d/pipeline/event_media.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "oad2d/core/error.hpp"
#include "oad2d/vision/pose_video.hpp"
#include "oad2d/vision/video_io.hpp"

namespace oad2d::pipeline {

Privacy parse_privacy(const std::string& text) {
  if (text == "full") return Privacy::Full;
  if (text == "skeleton") return Privacy::Skeleton;
  throw UsageError("--privacy must be full or skeleton, not '" + text + "'");
}

std::string privacy_name(Privacy p) { return p == Privacy::Full ? "full" : "skeleton"; }

EventMedia::EventMedia(MediaParams params, Privacy privacy) : params_(params), privacy_(privacy) {}

void EventMedia::push(const vision::Frame& frame, const std::vector<vision::TrackedPerson>& people) {
  cv::Mat canvas = privacy_ == Privacy::Full ? frame.image.clone() : cv::Mat::zeros(frame.image.size(), CV_8UC3);
  vision::draw_pose_people(canvas, people);
  const int longer = std::max(canvas.cols, canvas.rows);
  if (params_.max_side > 0 && longer > params_.max_side) {
    const double s = static_cast<double>(params_.max_side) / longer;
    cv::Mat small;
    cv::resize(canvas, small, cv::Size(), s, s, cv::INTER_AREA);
    canvas = small;
  }
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", canvas, jpeg, {cv::IMWRITE_JPEG_QUALITY, params_.jpeg_quality});
  std::lock_guard<std::mutex> lock(mutex_);
  frames_.push_back({frame.timestamp, std::string(jpeg.begin(), jpeg.end())});
  while (!frames_.empty() && frames_.back().time_s - frames_.front().time_s > params_.keep_s) frames_.pop_front();
}

std::string EventMedia::snapshot(double t) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (frames_.empty()) return "";
  auto best = std::min_element(frames_.begin(), frames_.end(), [t](const Kept& a, const Kept& b) {
    return std::abs(a.time_s - t) < std::abs(b.time_s - t);
  });
  return best->jpeg;
}

std::string EventMedia::newest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return frames_.empty() ? "" : frames_.back().jpeg;
}

double EventMedia::newest_s() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return frames_.empty() ? -1.0 : frames_.back().time_s;
}

int EventMedia::write_clip(const std::string& path, double t0, double t1) const {
  std::vector<Kept> span;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Kept& k : frames_)
      if (k.time_s >= t0 && k.time_s <= t1) span.push_back(k);
  }
  if (span.empty()) return 0;
  const double fps = span.size() > 1 ? (span.size() - 1) / std::max(span.back().time_s - span.front().time_s, 1e-3) : 1.0;
  vision::VideoWriter writer(path, std::clamp(fps, 1.0, 120.0));
  cv::Size size;
  for (const Kept& k : span) {
    cv::Mat img = cv::imdecode(std::vector<uchar>(k.jpeg.begin(), k.jpeg.end()), cv::IMREAD_COLOR);
    if (img.empty()) continue;
    if (size.empty()) size = img.size();
    if (img.size() != size) cv::resize(img, img, size);  // the stream changed resolution on a reconnect
    writer.write(img);
  }
  writer.commit();
  return static_cast<int>(writer.frames_written());
}

}  // namespace oad2d::pipeline
