// The `oad2d pose` pipeline (see pose_video.hpp).
#include "oad2d/vision/pose_video.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>

#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "oad2d/core/error.hpp"
#include "oad2d/core/progress.hpp"
#include "oad2d/vision/overlay.hpp"
#include "oad2d/vision/pose_stream.hpp"

namespace oad2d::vision {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

cv::Scalar id_color(int id) {
  static const cv::Scalar palette[] = {{255, 128, 0}, {0, 200, 255}, {255, 0, 128}, {0, 255, 128},
                                       {128, 0, 255}, {255, 255, 0}, {0, 128, 255}, {200, 200, 200}};
  return palette[(id % 8 + 8) % 8];
}

cv::Mat overlay_frame(const Frame& frame, const std::vector<TrackedPerson>& people,
                      const FlowField* flow, const std::vector<cv::Rect>& proposals, int max_width) {
  cv::Mat canvas = frame.image.clone();
  for (const cv::Rect& r : proposals) cv::rectangle(canvas, r, cv::Scalar(90, 90, 90), 1);
  draw_pose_people(canvas, people);
  char text[96];
  std::snprintf(text, sizeof text, "frame %lld  t=%.2fs  people %zu",
                static_cast<long long>(frame.index), frame.timestamp, people.size());
  // The frame line is the left half's title (a separate label would sit under it).
  cv::Mat panel;
  if (flow && !flow->empty()) panel = flow_panel(canvas, *flow, text, 0.f);
  else panel = side_by_side(canvas, cv::Mat::zeros(canvas.size(), CV_8UC3), text, "no flow");
  if (max_width > 0 && panel.cols > max_width) {
    const double s = static_cast<double>(max_width) / panel.cols;
    cv::resize(panel, panel, cv::Size(max_width, std::max(1, static_cast<int>(panel.rows * s + 0.5))),
               0, 0, cv::INTER_AREA);
  }
  // Even sizes keep every codec happy.
  return panel(cv::Rect(0, 0, panel.cols & ~1, panel.rows & ~1)).clone();
}

}  // namespace

ProposalMode parse_proposal_mode(const std::string& s) {
  if (s == "auto") return ProposalMode::Auto;
  if (s == "on") return ProposalMode::On;
  if (s == "off") return ProposalMode::Off;
  throw UsageError("--proposals must be auto, on or off (got '" + s + "')");
}

void draw_pose_people(cv::Mat& image, const std::vector<TrackedPerson>& people) {
  const auto& bones = pose_bones();
  const int W = image.cols, H = image.rows;
  for (const auto& p : people) {
    std::vector<cv::Point2f> joints;
    for (const auto& q : p.pose.image) joints.emplace_back(q.x, q.y);
    std::vector<bool> inferred(p.inferred.begin(), p.inferred.end());
    if (inferred.size() != joints.size()) inferred.assign(joints.size(), false);
    std::vector<float> conf = p.confidence;
    if (conf.size() != joints.size()) conf.assign(joints.size(), 1.0f);
    // Small people get thin lines.
    const float h = std::max(p.box.height, p.box.width);
    SkeletonStyle style;
    style.bone_color = id_color(p.id);
    style.joint_radius = std::clamp(static_cast<int>(h / 45), 1, 4);
    style.bone_thickness = h < 120 ? 1 : 2;
    style.min_confidence = 0.2f;
    draw_skeleton(image, joints, bones, conf, inferred, style);
    if (p.observed && p.pose.roi.valid()) {
      RotatedRoi r;
      r.center = norm_to_px({p.pose.roi.x_center, p.pose.roi.y_center}, W, H);
      r.size = cv::Size2f(p.pose.roi.width * W, p.pose.roi.height * H);
      r.rotation = p.pose.roi.rotation;
      draw_rotated_box(image, r, id_color(p.id) * 0.6, 1);
    }
    const cv::Point label(static_cast<int>(p.box.x), static_cast<int>(std::max(0.f, p.box.y - 16)));
    draw_label(image, (p.observed ? "#" : "#~") + std::to_string(p.id), label, id_color(p.id), 0.4);
  }
}

PoseVideoSummary run_pose_video(const PoseVideoOptions& o) {
  const auto t0 = Clock::now();
  PoseVideoSummary s;
  VideoReader reader(o.input, o.reader);  // InputError naming the input when unreadable
  PoseStream stream(o);                   // the models (and the thread count)
  s.threads = stream.threads();
  s.detector_model = stream.detector_model();
  s.landmark_model = stream.landmark_model();

  const bool files = !o.out_dir.empty();
  std::unique_ptr<VideoWriter> video;
  if (files) {
    std::error_code ec;
    std::filesystem::create_directories(o.out_dir, ec);
    if (ec) throw Error(o.out_dir + ": cannot create the output folder: " + ec.message());
    if (o.png_every > 0) std::filesystem::create_directories(o.out_dir + "/overlay", ec);
    if (o.overlay_video) video = std::make_unique<VideoWriter>(o.out_dir + "/overlay.avi", reader.fps());
  }

  std::int64_t total = reader.frame_count();
  if (o.max_frames >= 0 && (total < 0 || total > o.max_frames)) total = o.max_frames;
  ProgressBar bar("pose", std::max<std::int64_t>(0, total), "frames");
  if (!o.progress) bar.set_output(&std::cerr, false);

  std::vector<PoseRecord> records;
  PoseRunInfo info;
  info.video = o.input;
  info.model = pose_model_complexity_name(o.model);
  info.flow = o.flow_enabled ? flow_method_name(o.flow) : "none";
  info.width = reader.size().width;
  info.height = reader.size().height;
  info.fps = reader.fps();
  std::set<int> ids;

  Frame frame;
  while ((o.max_frames < 0 || s.frames < o.max_frames) && reader.next(frame)) {
    if (o.frame_hook) o.frame_hook(frame);
    const PoseFrameResult r = stream.push(frame);
    for (const auto& p : r.people) {
      ids.insert(p.id);
      if (!p.observed) ++s.propagated_poses;
      for (auto f : p.inferred) s.inferred_joints += f ? 1 : 0;
    }
    for (auto& rec : r.records()) records.push_back(std::move(rec));
    info.frames.emplace_back(frame.index, frame.timestamp);
    const bool png = files && o.png_every > 0 && s.frames % o.png_every == 0;
    if (video || png) {
      const cv::Mat panel = overlay_frame(frame, r.people, r.flow.empty() ? nullptr : &r.flow,
                                          r.proposals, o.overlay_max_width);
      if (video) video->write(panel);
      if (png) {
        char name[64];
        std::snprintf(name, sizeof name, "/overlay/frame_%06lld.png", static_cast<long long>(frame.index));
        write_image(o.out_dir + name, panel);
      }
    }
    ++s.frames;
    bar.advance();
  }
  bar.finish();
  s.truncated = reader.truncated();
  s.records = static_cast<std::int64_t>(records.size());
  s.people = static_cast<int>(ids.size());
  s.tracker = stream.tracker_stats();
  s.proposals = stream.proposals_enabled();
  s.model_seconds = stream.model_seconds();
  s.flow_seconds = stream.flow_seconds();
  if (files) {
    write_pose_outputs(o.out_dir, records, info);
    if (video && video->frames_written() > 0) video->commit();
  }
  if (o.records_out) *o.records_out = std::move(records);
  s.seconds = since(t0);
  s.fps = s.seconds > 0 ? s.frames / s.seconds : 0;
  return s;
}

}  // namespace oad2d::vision
