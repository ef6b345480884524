// PoseStream (see pose_stream.hpp): the per-frame core of `oad2d pose`.
#include "oad2d/vision/pose_stream.hpp"

#include <algorithm>
#include <chrono>

#include "oad2d/core/error.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/vision/blazepose_roi.hpp"

namespace oad2d::vision {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool want_proposals(ProposalMode m, cv::Size size) {
  if (m == ProposalMode::On) return true;
  if (m == ProposalMode::Off) return false;
  // Larger than 720 px: surveillance views (vtest.avi is 768×576) where people are small. At
  // 640×480 proposals changed no verdict on the seven UP-Fall clips and cost 1.6–2.4× the time
  // (docs/analyze.md, "Speed and memory").
  return std::max(size.width, size.height) > 720;
}

std::string frame_label(const Frame& f) { return "frame " + std::to_string(f.index); }

}  // namespace

std::vector<PoseRecord> PoseFrameResult::records() const {
  std::vector<PoseRecord> out;
  out.reserve(people.size());
  for (const TrackedPerson& p : people) {
    PoseRecord r;
    r.frame_index = frame_index;
    r.time_s = time_s;
    r.person_id = p.id;
    r.observed = p.observed;
    r.score = p.observed ? p.pose.score : 0.0f;
    r.image = p.pose.image;
    r.world = p.pose.world;
    r.visibility = p.pose.visibility;
    r.presence = p.pose.presence;
    r.confidence = p.confidence;
    r.inferred = p.inferred;
    out.push_back(std::move(r));
  }
  return out;
}

RotatedRoi roi_pixels(const TrackedPerson& person, cv::Size frame_size) {
  RotatedRoi r;
  const Roi& roi = person.pose.roi;
  if (!roi.valid() || frame_size.width <= 0 || frame_size.height <= 0) return r;
  const int W = frame_size.width, H = frame_size.height;
  r.center = norm_to_px({roi.x_center, roi.y_center}, W, H);
  r.size = cv::Size2f(roi.width * W, roi.height * H);
  r.rotation = roi.rotation;
  return r;
}

// A frame's detector looks: the full frame and the motion proposals' crops (a handful).
constexpr int kMaxDetectorWorkers = 8;

struct PoseStream::Impl {
  PoseVideoOptions options;
  std::unique_ptr<PoseDetector> detector;
  std::unique_ptr<PoseLandmarkModel> landmarks;
  std::unique_ptr<PoseTracker> tracker;  // built on the first frame (proposals need its size)
  FlowEstimator flow_estimator;
  PoseTrackerStats empty_stats;
  Frame prev;
  cv::Size size;
  std::int64_t frames = 0;
  double last_time = 0;
  bool proposals = false;
  int threads = 0;
  std::string detector_path, landmark_path;
  double model_seconds = 0, flow_seconds = 0;

  explicit Impl(const PoseVideoOptions& o) : options(o), flow_estimator(o.flow) {
    // The networks keep the intra-op count of the thread policy (one, for streaming); the
    // policy's threads become workers that share each frame's crops.
    threads = o.threads > 0 ? o.threads : nn::policy_threads();
    PoseDetectorOptions dopt;
    dopt.model_path = o.detector_model;
    dopt.min_score = o.detector_min_score;
    // More workers than a frame has tasks would only hold idle copies of the networks.
    dopt.workers = std::min(threads, kMaxDetectorWorkers);
    detector = std::make_unique<PoseDetector>(dopt);
    PoseLandmarkModelOptions lopt;
    lopt.model_path = o.landmark_model;
    lopt.complexity = o.model;
    lopt.workers = std::max(1, std::min(threads, o.tracker.max_people));
    landmarks = std::make_unique<PoseLandmarkModel>(lopt);
    detector_path = detector->model_path();
    landmark_path = landmarks->model_path();
  }
};

PoseStream::PoseStream(const PoseVideoOptions& options) : impl_(std::make_unique<Impl>(options)) {}
PoseStream::~PoseStream() = default;

PoseFrameResult PoseStream::push(const Frame& frame) { return push(frame, FlowField{}, 0.0); }

PoseFrameResult PoseStream::push(const Frame& frame, FlowField backward_flow, double flow_seconds) {
  Impl& s = *impl_;
  if (frame.empty() || frame.image.type() != CV_8UC3)
    throw InputError(frame_label(frame) + ": expected a non-empty 8-bit BGR image");
  if (s.frames == 0) {
    s.size = frame.size();
    s.proposals = want_proposals(s.options.proposals, s.size);
    PoseTrackerOptions topt = s.options.tracker;
    topt.use_proposals = s.proposals;
    s.tracker = std::make_unique<PoseTracker>(*s.detector, *s.landmarks, topt);
  } else {
    if (frame.size() != s.size)
      throw InputError(frame_label(frame) + ": size " + std::to_string(frame.width()) + "x" +
                       std::to_string(frame.height()) + " differs from the first frame's " +
                       std::to_string(s.size.width) + "x" + std::to_string(s.size.height));
    if (!(frame.timestamp > s.last_time))
      throw InputError(frame_label(frame) + ": time stamp " + std::to_string(frame.timestamp) +
                       " s does not increase (previous " + std::to_string(s.last_time) + " s)");
  }

  PoseFrameResult r;
  r.frame_index = frame.index;
  r.time_s = frame.timestamp;
  r.frame_size = frame.size();
  if (s.options.flow_enabled && !s.prev.empty()) {
    if (!backward_flow.empty() && backward_flow.flow.size() == frame.size()) {
      r.flow = std::move(backward_flow);
      r.flow_seconds = flow_seconds;
    } else {
      const auto tf = Clock::now();
      r.flow = s.flow_estimator.backward(frame.image, s.prev.image);
      r.flow_seconds = since(tf);
    }
  }
  const auto tm = Clock::now();
  r.people = s.tracker->process(frame, r.flow.empty() ? nullptr : &r.flow);
  r.model_seconds = since(tm);
  r.proposals = s.tracker->last_proposals();
  s.model_seconds += r.model_seconds;
  s.flow_seconds += r.flow_seconds;
  // The next frame's flow needs this one (VideoReader allocates anew while it is shared).
  s.prev = frame;
  s.last_time = frame.timestamp;
  ++s.frames;
  return r;
}

FlowAhead::FlowAhead(const PoseVideoOptions& options) : enabled_(options.flow_enabled), estimator_(options.flow) {}

FlowField FlowAhead::next(const Frame& frame, double& seconds) {
  seconds = 0;
  FlowField f;
  if (enabled_ && !prev_.empty() && !frame.empty() && frame.size() == prev_.size() &&
      frame.image.type() == prev_.image.type() && frame.image.type() == CV_8UC3) {
    const auto t = Clock::now();
    f = estimator_.backward(frame.image, prev_.image);
    seconds = since(t);
  }
  prev_ = frame;
  return f;
}

std::int64_t PoseStream::frames() const { return impl_->frames; }
const PoseTrackerStats& PoseStream::tracker_stats() const {
  return impl_->tracker ? impl_->tracker->stats() : impl_->empty_stats;
}
bool PoseStream::proposals_enabled() const { return impl_->proposals; }
int PoseStream::threads() const { return impl_->threads; }
const std::string& PoseStream::detector_model() const { return impl_->detector_path; }
const std::string& PoseStream::landmark_model() const { return impl_->landmark_path; }
double PoseStream::model_seconds() const { return impl_->model_seconds; }
double PoseStream::flow_seconds() const { return impl_->flow_seconds; }

}  // namespace oad2d::vision
