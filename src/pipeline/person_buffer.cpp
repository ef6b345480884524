#include "oad2d/pipeline/person_buffer.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "oad2d/vision/flow_viz.hpp"
#include "oad2d/vision/occlusion.hpp"
#include "oad2d/vision/overlay.hpp"

namespace oad2d::pipeline {

PersonBuffer::PersonBuffer(int id, ThumbnailOptions thumbnails) : options_(thumbnails) { track_.id = id; }

void PersonBuffer::trim_before(double t) {
  auto& f = track_.frames;
  auto keep = std::find_if(f.begin(), f.end(), [t](const vision::TrackedFrame& x) { return x.time_s >= t; });
  if (keep != f.begin()) f.erase(f.begin(), keep);
  auto thumb = std::find_if(thumbnails_.begin(), thumbnails_.end(), [t](const ReportThumbnail& x) { return x.time_s >= t; });
  if (thumb != thumbnails_.begin()) thumbnails_.erase(thumbnails_.begin(), thumb);
}

void PersonBuffer::push(const vision::TrackedPerson& person, const vision::Frame& frame,
                        const vision::FlowField& flow, std::int64_t frame_index, double time_s) {
  track_.frames.push_back({frame_index, time_s, person});
  // Thumbnails of observed poses only: a pose carried by the flow shows where the person was
  // guessed to be, which is not what a reader wants to look at.
  if (person.observed && time_s >= next_thumbnail_s_ && !frame.empty()) add_thumbnail(person, frame, flow, time_s);
}

void PersonBuffer::add_thumbnail(const vision::TrackedPerson& person, const vision::Frame& frame,
                                 const vision::FlowField& flow, double time_s) {
  std::string jpeg = person_thumbnail_jpeg(person, frame, flow, options_.height, options_.jpeg_quality);
  if (jpeg.empty()) return;
  thumbnails_.push_back({time_s, std::move(jpeg)});
  next_thumbnail_s_ = time_s + options_.every_s;
  if (options_.max_count > 0 && static_cast<int>(thumbnails_.size()) > options_.max_count) {
    // Keep the spread over the whole track: drop every other one and halve the rate.
    std::vector<ReportThumbnail> kept;
    for (std::size_t i = 0; i < thumbnails_.size(); i += 2) kept.push_back(std::move(thumbnails_[i]));
    thumbnails_ = std::move(kept);
    options_.every_s *= 2;
    next_thumbnail_s_ = thumbnails_.back().time_s + options_.every_s;
  }
}

std::string person_thumbnail_jpeg(const vision::TrackedPerson& person, const vision::Frame& frame,
                                  const vision::FlowField& flow, int height, int jpeg_quality) {
  if (frame.empty() || person.pose.image.empty()) return {};
  // A square crop around the landmark box with a margin, at least 48 px, clipped to the frame.
  const cv::Rect2f b = person.box;
  const float side = std::max({b.width, b.height, 32.0f}) * 1.35f;
  const cv::Point2f c(b.x + b.width / 2, b.y + b.height / 2);
  cv::Rect crop(static_cast<int>(std::floor(c.x - side / 2)), static_cast<int>(std::floor(c.y - side / 2)),
                static_cast<int>(std::ceil(side)), static_cast<int>(std::ceil(side)));
  crop &= cv::Rect(0, 0, frame.width(), frame.height());
  if (crop.width < 4 || crop.height < 4) return {};

  cv::Mat left = frame.image(crop).clone();
  std::vector<cv::Point2f> joints;
  for (const auto& p : person.pose.image) joints.emplace_back(p.x - crop.x, p.y - crop.y);
  std::vector<bool> inferred(person.inferred.begin(), person.inferred.end());
  if (inferred.size() != joints.size()) inferred.assign(joints.size(), false);
  std::vector<float> confidence = person.confidence;
  if (confidence.size() != joints.size()) confidence.assign(joints.size(), 1.0f);
  vision::SkeletonStyle style;
  style.bone_thickness = crop.height < 160 ? 1 : 2;
  style.joint_radius = std::clamp(crop.height / 60, 1, 4);
  style.min_confidence = 0.2f;
  vision::draw_skeleton(left, joints, vision::pose_bones(), confidence, inferred, style);

  cv::Mat right;
  if (!flow.empty()) {
    const cv::Mat colour = vision::flow_to_color(flow, frame.size());
    right = colour(crop).clone();
  } else {
    right = cv::Mat::zeros(left.size(), CV_8UC3);
  }
  cv::Mat panel;
  cv::hconcat(left, right, panel);
  const double s = static_cast<double>(height) / panel.rows;
  cv::resize(panel, panel, cv::Size(std::max(1, static_cast<int>(panel.cols * s + 0.5)), height), 0, 0,
             s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".jpg", panel, bytes, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality})) return {};
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace oad2d::pipeline
