// Multi-person pose tracking (see pose_tracker.hpp).
#include "oad2d/vision/pose_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include <spdlog/spdlog.h>

#include "oad2d/core/error.hpp"

namespace oad2d::vision {
namespace {

cv::Point2f center(const cv::Rect2f& r) { return {r.x + r.width / 2, r.y + r.height / 2}; }

float rect_iou(const cv::Rect2f& a, const cv::Rect2f& b) {
  const float inter = (a & b).area();
  const float uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0f;
}

}  // namespace

// ---- Hungarian ----------------------------------------------------------------------------

std::vector<int> hungarian_assign(const std::vector<double>& cost, int rows, int cols,
                                  double infeasible) {
  if (rows < 0 || cols < 0 || cost.size() != static_cast<std::size_t>(rows) * cols)
    throw Error("hungarian_assign: cost has " + std::to_string(cost.size()) + " entries for " +
                std::to_string(rows) + "×" + std::to_string(cols));
  std::vector<int> result(rows, -1);
  if (rows == 0 || cols == 0) return result;
  // Square problem of side n, padded with a cost above every real one so that padding is
  // only used when nothing else is left; infeasible entries cost `big` too.
  const int n = std::max(rows, cols);
  double maxc = 0;
  for (double c : cost)
    if (c < infeasible) maxc = std::max(maxc, std::fabs(c));
  const double big = (maxc + 1) * (n + 1) * 4;
  auto a = [&](int i, int j) -> double {  // 1-based
    if (i > rows || j > cols) return big;
    const double c = cost[static_cast<std::size_t>(i - 1) * cols + (j - 1)];
    return c >= infeasible ? big : c;
  };
  // Potentials u (rows), v (cols), p[j] = row matched to column j, way = augmenting path.
  std::vector<double> u(n + 1, 0), v(n + 1, 0);
  std::vector<int> p(n + 1, 0), way(n + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(n + 1, std::numeric_limits<double>::infinity());
    std::vector<char> used(n + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = std::numeric_limits<double>::infinity();
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = a(i0, j) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  for (int j = 1; j <= n; ++j) {
    const int i = p[j];
    if (i >= 1 && i <= rows && j <= cols &&
        cost[static_cast<std::size_t>(i - 1) * cols + (j - 1)] < infeasible)
      result[i - 1] = j - 1;
  }
  return result;
}

// ---- IdentityTracker ----------------------------------------------------------------------

IdentityTracker::IdentityTracker(const IdentityTrackerOptions& options) : options_(options) {}

std::optional<cv::Rect2f> IdentityTracker::predict(int id, double time_s) const {
  for (const auto& t : tracks_) {
    if (t.id != id) continue;
    const float dt = static_cast<float>(time_s - t.time);
    return cv::Rect2f(t.box.x + t.velocity.x * dt, t.box.y + t.velocity.y * dt, t.box.width,
                      t.box.height);
  }
  return std::nullopt;
}

std::vector<int> IdentityTracker::lost_ids() const {
  std::vector<int> ids;
  for (const auto& t : tracks_)
    if (t.lost > 0) ids.push_back(t.id);
  return ids;
}

int IdentityTracker::lost_frames(int id) const {
  for (const auto& t : tracks_)
    if (t.id == id) return t.lost;
  return -1;
}

double IdentityTracker::cost(const Track& t, const IdentityObservation& o, double time_s) const {
  const float dt = static_cast<float>(time_s - t.time);
  const cv::Rect2f pred(t.box.x + t.velocity.x * dt, t.box.y + t.velocity.y * dt, t.box.width,
                        t.box.height);
  const double side = 0.5 * (std::max(pred.width, pred.height) + std::max(o.box.width, o.box.height));
  if (!(side > 0)) return std::numeric_limits<double>::infinity();
  const cv::Point2f d = center(pred) - center(o.box);
  const double dist = std::hypot(d.x, d.y) / side;
  const double gate =
      options_.max_center_distance * (1.0 + options_.lost_gate_growth * std::min(t.lost, 4));
  if (dist > gate) return std::numeric_limits<double>::infinity();
  double c = dist + (1.0 - rect_iou(pred, o.box));
  if (o.hint == t.id) c = std::max(0.0, c - options_.hint_bonus);
  return c;
}

std::vector<int> IdentityTracker::update(const std::vector<IdentityObservation>& obs,
                                         double time_s) {
  const int rows = static_cast<int>(tracks_.size()), cols = static_cast<int>(obs.size());
  constexpr double kInfeasible = 1e9;
  std::vector<double> cost_matrix(static_cast<std::size_t>(rows) * cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) {
      const double c = cost(tracks_[i], obs[j], time_s);
      cost_matrix[static_cast<std::size_t>(i) * cols + j] = std::isfinite(c) ? c : kInfeasible;
    }
  const std::vector<int> match = hungarian_assign(cost_matrix, rows, cols, kInfeasible);

  std::vector<int> ids(obs.size(), -1);
  for (int i = 0; i < rows; ++i) {
    Track& t = tracks_[i];
    if (match[i] < 0) {
      ++t.lost;
      continue;
    }
    const IdentityObservation& o = obs[match[i]];
    const double dt = time_s - t.time;
    if (dt > 0) {
      const cv::Point2f v = (center(o.box) - center(t.box)) * static_cast<float>(1.0 / dt);
      const float s = static_cast<float>(options_.velocity_smoothing);
      t.velocity = t.seen > 1 ? s * v + (1 - s) * t.velocity : v;
    }
    t.box = o.box;
    t.time = time_s;
    t.lost = 0;
    ++t.seen;
    ids[match[i]] = t.id;
  }
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& t) { return t.lost > options_.max_lost_frames; }),
                tracks_.end());
  for (int j = 0; j < cols; ++j) {
    if (ids[j] >= 0) continue;
    Track t;
    t.id = next_id_++;
    t.box = obs[j].box;
    t.time = time_s;
    t.seen = 1;
    tracks_.push_back(t);
    ids[j] = t.id;
  }
  return ids;
}

// ---- PoseTracker --------------------------------------------------------------------------

struct PoseTracker::Track {
  int id = -1;
  bool has_roi = false;
  Roi roi;
  PoseLandmarks last;
  int lost = 0;
  LandmarksSmoother image_filter{pose_landmark_filter_params()};
  LandmarksSmoother aux_filter{pose_auxiliary_filter_params()};
  LandmarksSmoother world_filter{pose_world_filter_params()};
  VisibilitySmoother visibility_filter;
  OcclusionCompleter occlusion;

  explicit Track(int i, const OcclusionOptions& o) : id(i), occlusion(o) {}
  void reset_filters() {
    image_filter.reset();
    aux_filter.reset();
    world_filter.reset();
    visibility_filter.reset();
  }
};

struct PoseTracker::Candidate {
  PoseLandmarks pose;
  int hint = -1;
  bool from_detection = false;
  cv::Rect2f box;
};

// Mid-point of the hips (landmarks 23, 24), pixels.
static cv::Point2f hip_center_px(const PoseLandmarks& p) {
  return {0.5f * (p.image[23].x + p.image[24].x), 0.5f * (p.image[23].y + p.image[24].y)};
}

float pose_distance(const std::vector<cv::Point3f>& a, const cv::Rect2f& box_a,
                    const std::vector<cv::Point3f>& b, const cv::Rect2f& box_b) {
  static const int major[] = {11, 12, 13, 14, 15, 16, 23, 24, 25, 26, 27, 28};
  const float height = std::max(box_a.height, box_b.height);
  if (!(height > 0) || a.size() < 29 || b.size() < 29) return std::numeric_limits<float>::infinity();
  double sum = 0;
  for (int j : major) sum += std::hypot(a[j].x - b[j].x, a[j].y - b[j].y);
  return static_cast<float>(sum / std::size(major) / height);
}

cv::Rect2f landmark_box(const std::vector<cv::Point3f>& pts, const std::vector<float>& vis,
                        float min_visibility) {
  auto box_of = [&](bool use_vis) {
    float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
    int n = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!std::isfinite(pts[i].x) || !std::isfinite(pts[i].y)) continue;
      if (use_vis && (i >= vis.size() || vis[i] < min_visibility)) continue;
      x0 = std::min(x0, pts[i].x);
      y0 = std::min(y0, pts[i].y);
      x1 = std::max(x1, pts[i].x);
      y1 = std::max(y1, pts[i].y);
      ++n;
    }
    return std::make_pair(n, cv::Rect2f(x0, y0, std::max(0.f, x1 - x0), std::max(0.f, y1 - y0)));
  };
  auto [n, box] = box_of(true);
  if (n < 3) box = box_of(false).second;
  return box;
}

PoseTracker::PoseTracker(const PoseDetector& detector, const PoseLandmarkModel& landmarks,
                         const PoseTrackerOptions& options)
    : detector_(detector), landmarks_(landmarks), options_(options), identities_(options.identity) {
  options_.identity.max_lost_frames = options.max_lost_frames;
  identities_ = IdentityTracker(options_.identity);
  if (options_.use_proposals) proposer_ = std::make_unique<PersonProposer>();
}

PoseTracker::~PoseTracker() = default;

PoseTracker::Track& PoseTracker::track_for(int id) {
  for (auto& t : tracks_)
    if (t->id == id) return *t;
  tracks_.push_back(std::make_unique<Track>(id, options_.occlusion));
  return *tracks_.back();
}

std::vector<PoseTracker::Candidate> PoseTracker::track_existing(const Frame& frame) {
  std::vector<Candidate> out;
  const int W = frame.width(), H = frame.height();
  // The previous frame's ROI of every track (a track lost for a few frames retries its carried
  // ROI), all through the landmark model in one batch.
  std::vector<Roi> rois;
  std::vector<int> ids;
  for (auto& t : tracks_) {
    if (!t->has_roi || t->lost > options_.propagate_lost_frames) continue;
    if (roi_object_scale_px(t->roi, W, H) < options_.min_roi_side_px) continue;
    rois.push_back(t->roi);
    ids.push_back(t->id);
  }
  stats_.landmark_runs += static_cast<std::int64_t>(rois.size());
  if (!rois.empty()) ++stats_.landmark_batches;
  std::vector<PoseLandmarks> poses = landmarks_.run_batch(frame.image, rois);
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (!poses[k].present()) continue;
    Candidate c;
    c.box = landmark_box(poses[k].image, poses[k].visibility);
    c.pose = std::move(poses[k]);
    c.hint = ids[k];
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<PoseTracker::Candidate> PoseTracker::detect_new(const Frame& frame, const FlowField* flow,
                                                            const std::vector<Candidate>& tracked) {
  (void)flow;
  const int W = frame.width(), H = frame.height();
  std::vector<Candidate> out;
  int n_dets = 0, n_small = 0, n_known = 0, n_absent = 0;
  // BlazePose's detector was trained for one person per image and tends to report only the
  // most prominent of a group: the people we already have are painted over (mid grey) before
  // it looks, and again after each round that found someone new.
  cv::Mat masked;
  auto mask = [&](const Candidate& c) {
    if (masked.empty()) masked = frame.image.clone();
    const float m = options_.mask_margin;
    const cv::Rect2f b(c.box.x - m * c.box.width, c.box.y - m * c.box.height,
                       c.box.width * (1 + 2 * m), c.box.height * (1 + 2 * m));
    cv::rectangle(masked, cv::Rect(b) & cv::Rect(0, 0, W, H), cv::Scalar(128, 128, 128), cv::FILLED);
  };
  if (options_.mask_tracked)
    for (const auto& c : tracked) mask(c);
  // A detection is a pose we already have when its hip centre is that pose's.
  auto known = [&](cv::Point2f hip_px, const Candidate& c) {
    const cv::Point2f h = hip_center_px(c.pose);
    return cv::norm(h - hip_px) < options_.known_distance * roi_object_scale_px(c.pose.roi, W, H);
  };
  for (int round = 0; round < std::max(1, options_.detection_rounds); ++round) {
    const cv::Mat& view = masked.empty() ? frame.image : masked;
    stats_.detector_runs += 1 + static_cast<std::int64_t>(last_proposals_.size());
    std::vector<Detection> dets = detector_.detect_with_regions(view, last_proposals_);
    if (!last_proposals_.empty())
      dets = weighted_nms(dets, detector_.options().nms_threshold, detector_.options().max_detections);
    n_dets += static_cast<int>(dets.size());
    int added = 0;
    for (const Detection& d : dets) {
      const Roi roi = roi_from_detection(d, W, H);
      if (!roi.valid() || roi_object_scale_px(roi, W, H) < options_.min_roi_side_px) {
        ++n_small;
        continue;
      }
      const cv::Point2f hip = norm_to_px(d.keypoints[0], W, H);
      if (std::any_of(tracked.begin(), tracked.end(), [&](const Candidate& c) { return known(hip, c); }) ||
          std::any_of(out.begin(), out.end(), [&](const Candidate& c) { return known(hip, c); })) {
        ++n_known;
        continue;
      }
      ++stats_.landmark_runs;
      ++stats_.landmark_batches;
      PoseLandmarks p = landmarks_.run(frame.image, roi);  // on the real pixels
      if (!p.present()) {
        ++n_absent;
        continue;
      }
      Candidate c;
      c.box = landmark_box(p.image, p.visibility);
      c.pose = std::move(p);
      c.from_detection = true;
      out.push_back(std::move(c));
      mask(out.back());
      ++added;
    }
    if (added == 0) break;
  }
  spdlog::debug("pose tracker: frame {}: {} detections ({} proposal crops): {} new, {} known, "
                "{} too small, {} without a pose", frame.index, n_dets, last_proposals_.size(),
                out.size(), n_known, n_small, n_absent);
  return out;
}

std::vector<TrackedPerson> PoseTracker::process(const Frame& frame, const FlowField* flow) {
  if (frame.empty()) throw UsageError("PoseTracker::process: empty frame");
  const std::int64_t n = stats_.frames++;
  if (options_.complete_occlusions) cv::cvtColor(frame.image, gray_, cv::COLOR_BGR2GRAY);
  if (proposer_) {
    last_proposals_ = proposer_->propose(frame.image, flow);
    stats_.proposals += static_cast<std::int64_t>(last_proposals_.size());
  }

  std::vector<Candidate> cands = track_existing(frame);
  // A track that has just been lost asks for the detector at once; while it stays lost (its
  // carried ROI is retried every frame above), every `lost_detect_interval` frames. The default,
  // 1, is every frame: on vtest.avi that is 5.5 looks a frame, 40 % of the front end, and
  // spacing them out finds people later (2: 8 % fewer poses; docs/speed.md).
  bool someone_just_lost = false, someone_lost = false;
  for (const auto& t : tracks_) {
    const bool found = std::any_of(cands.begin(), cands.end(),
                                   [&](const Candidate& c) { return c.hint == t->id; });
    someone_lost = someone_lost || !found;
    someone_just_lost = someone_just_lost || (!found && t->lost == 0);
  }
  const bool lost_due = someone_lost && n - last_detect_frame_ >= std::max(1, options_.lost_detect_interval);
  const bool detect = tracks_.empty() || someone_just_lost || lost_due ||
                      (options_.detect_interval <= 1 || n % options_.detect_interval == 0);
  if (detect) last_detect_frame_ = n;
  if (detect) {
    auto fresh = detect_new(frame, flow, cands);
    cands.insert(cands.end(), std::make_move_iterator(fresh.begin()),
                 std::make_move_iterator(fresh.end()));
  }

  // One person, one pose: the higher pose flag wins overlapping pairs.
  std::stable_sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
    return a.pose.score > b.pose.score;
  });
  std::vector<Candidate> kept;
  for (auto& c : cands) {
    const bool dup = std::any_of(kept.begin(), kept.end(), [&](const Candidate& k) {
      return pose_distance(k.pose.image, k.box, c.pose.image, c.box) < options_.duplicate_distance;
    });
    if (!dup && static_cast<int>(kept.size()) < options_.max_people) kept.push_back(std::move(c));
  }

  std::vector<IdentityObservation> obs;
  for (const auto& c : kept) obs.push_back({c.box, c.hint});
  const std::vector<int> ids = identities_.update(obs, frame.timestamp);

  std::vector<TrackedPerson> out;
  std::vector<int> seen;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    Track& t = track_for(ids[i]);
    finish_observed(t, kept[i], frame, flow, out);
    seen.push_back(ids[i]);
  }
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    Track& t = **it;
    if (std::find(seen.begin(), seen.end(), t.id) != seen.end()) {
      ++it;
      continue;
    }
    ++t.lost;
    if (identities_.lost_frames(t.id) < 0) {  // closed by the identity tracker
      it = tracks_.erase(it);
      continue;
    }
    if (!finish_lost(t, frame, flow, out)) {  // merged into someone observed: close it
      it = tracks_.erase(it);
      continue;
    }
    ++it;
  }
  std::sort(out.begin(), out.end(),
            [](const TrackedPerson& a, const TrackedPerson& b) { return a.id < b.id; });
  return out;
}

void PoseTracker::finish_observed(Track& t, Candidate& c, const Frame& frame, const FlowField* flow,
                                  std::vector<TrackedPerson>& out) {
  const int W = frame.width(), H = frame.height();
  PoseLandmarks& p = c.pose;
  TrackedPerson person;
  person.id = t.id;
  person.from_detection = c.from_detection;
  if (options_.complete_occlusions) {
    t.occlusion.complete(p.image, p.visibility, p.presence, flow, frame.size(), person.inferred,
                         person.confidence, &gray_);
  } else {
    person.inferred.assign(p.image.size(), 0);
    person.confidence = p.visibility;
  }
  if (options_.smooth) {
    if (t.lost > 0) t.reset_filters();  // MediaPipe restarts its filters after a gap
    const float scale = roi_object_scale_px(p.roi, W, H);
    std::vector<float> v;
    for (const auto& q : p.image) v.insert(v.end(), {q.x, q.y, q.z});
    t.image_filter.apply(frame.timestamp, scale, v);
    for (std::size_t i = 0; i < p.image.size(); ++i) p.image[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
    std::vector<float> a = {p.aux[0].x * W, p.aux[0].y * H, 0.f, p.aux[1].x * W, p.aux[1].y * H, 0.f};
    t.aux_filter.apply(frame.timestamp, scale, a);
    p.aux = {cv::Point2f(a[0] / W, a[1] / H), cv::Point2f(a[3] / W, a[4] / H)};
    std::vector<float> w;
    for (const auto& q : p.world) w.insert(w.end(), {q.x, q.y, q.z});
    t.world_filter.apply(frame.timestamp, 1.0f, w);
    for (std::size_t i = 0; i < p.world.size(); ++i) p.world[i] = {w[3 * i], w[3 * i + 1], w[3 * i + 2]};
    t.visibility_filter.apply(p.visibility);
  }
  t.roi = p.next_roi(W, H);
  t.has_roi = t.roi.valid();
  t.lost = 0;
  t.last = p;
  person.pose = p;
  person.box = landmark_box(p.image, p.visibility);
  out.push_back(std::move(person));
}

bool PoseTracker::finish_lost(Track& t, const Frame& frame, const FlowField* flow,
                              std::vector<TrackedPerson>& out) {
  if (!options_.complete_occlusions || t.lost > options_.propagate_lost_frames) return true;
  TrackedPerson person;
  std::vector<cv::Point3f> pts;
  if (!t.occlusion.propagate_all(flow, frame.size(), pts, person.inferred, person.confidence))
    return true;
  // A lost track sitting on a person someone else tracks is that person's stale duplicate.
  const cv::Rect2f box = landmark_box(pts, {}, 0.0f);
  for (const auto& o : out)
    if (o.observed && pose_distance(o.pose.image, o.box, pts, box) < 2 * options_.duplicate_distance)
      return false;
  // Carry the ROI along with the body so that the landmark model can pick the person up again.
  cv::Point2f shift(0, 0);
  int n = 0;
  for (std::size_t i = 0; i < pts.size() && i < t.last.image.size(); ++i) {
    const cv::Point2f d(pts[i].x - t.last.image[i].x, pts[i].y - t.last.image[i].y);
    if (std::isfinite(d.x) && std::isfinite(d.y)) {
      shift += d;
      ++n;
    }
  }
  if (n > 0 && t.has_roi) {
    shift *= 1.0f / n;
    t.roi.x_center += shift.x / frame.width();
    t.roi.y_center += shift.y / frame.height();
  }
  t.last.image = pts;
  person.id = t.id;
  person.pose = t.last;
  person.observed = false;
  person.box = box;
  out.push_back(std::move(person));
  return true;
}

}  // namespace oad2d::vision
