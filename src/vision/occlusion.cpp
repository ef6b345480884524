// Occlusion completion with optical flow and a kinematic prior (see occlusion.hpp).
#include "oad2d/vision/occlusion.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

#include <opencv2/imgproc.hpp>

#include "oad2d/core/error.hpp"

namespace oad2d::vision {
namespace {

bool finite(cv::Point2f p) { return std::isfinite(p.x) && std::isfinite(p.y); }

float median(std::vector<float> v) {
  if (v.empty()) return 0.0f;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  float m = v[mid];
  if (v.size() % 2 == 0) {
    const float lower = *std::max_element(v.begin(), v.begin() + mid);
    m = 0.5f * (m + lower);
  }
  return m;
}

cv::Point2f median_displacement(const std::vector<cv::Point2f>& d) {
  std::vector<float> xs, ys;
  for (const auto& v : d) {
    xs.push_back(v.x);
    ys.push_back(v.y);
  }
  return {median(xs), median(ys)};
}

bool inside(cv::Point2f p, cv::Size s) {
  return p.x >= -0.5f && p.y >= -0.5f && p.x <= s.width - 0.5f && p.y <= s.height - 0.5f;
}

// Index of the bone (a, b) in pose_bones(), or -1.
int bone_index(int a, int b) {
  const auto& bones = pose_bones();
  for (std::size_t i = 0; i < bones.size(); ++i)
    if ((bones[i].first == a && bones[i].second == b) || (bones[i].first == b && bones[i].second == a))
      return static_cast<int>(i);
  return -1;
}

}  // namespace

const std::vector<std::pair<int, int>>& pose_bones() {
  // MediaPipe's POSE_CONNECTIONS (face, torso, arms with hands, legs with feet).
  static const std::vector<std::pair<int, int>> bones = {
      {0, 1},   {1, 2},   {2, 3},   {3, 7},   {0, 4},   {4, 5},   {5, 6},   {6, 8},
      {9, 10},  {11, 12}, {11, 13}, {13, 15}, {15, 17}, {15, 19}, {15, 21}, {17, 19},
      {12, 14}, {14, 16}, {16, 18}, {16, 20}, {16, 22}, {18, 20}, {11, 23}, {12, 24},
      {23, 24}, {23, 25}, {24, 26}, {25, 27}, {26, 28}, {27, 29}, {28, 30}, {29, 31},
      {30, 32}, {27, 31}, {28, 32}};
  return bones;
}

OcclusionCompleter::OcclusionCompleter(const OcclusionOptions& options) : options_(options) {
  if (options.flow_iterations < 1) throw UsageError("OcclusionOptions: flow_iterations must be ≥ 1");
}

void OcclusionCompleter::reset() {
  templates_.clear();
  prev_.clear();
  velocity_.clear();
  age_.clear();
  last_conf_.clear();
  bone_len_.clear();
  whole_lost_ = 0;
}

cv::Point2f OcclusionCompleter::flow_displacement(cv::Point2f q, const FlowField* flow,
                                                  bool* ok) const {
  *ok = false;
  if (!flow || flow->empty() || !finite(q) || !flow->contains(q)) return {0, 0};
  const auto moved = propagate_points(*flow, {q}, options_.flow_iterations);
  if (moved.empty() || !finite(moved[0])) return {0, 0};
  *ok = true;
  return moved[0] - q;
}

float OcclusionCompleter::person_size() const {
  float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
  for (const auto& p : prev_) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  return x1 > x0 ? std::hypot(x1 - x0, y1 - y0) : 0.0f;
}

void OcclusionCompleter::remember(const std::vector<cv::Point3f>& points,
                                  const std::vector<std::uint8_t>& observed) {
  const std::size_t J = points.size();
  if (prev_.size() != J) {
    velocity_.assign(J, {0, 0});
    age_.assign(J, 0);
    last_conf_.assign(J, 0.0f);
  } else {
    for (std::size_t j = 0; j < J; ++j) {
      const cv::Point2f d(points[j].x - prev_[j].x, points[j].y - prev_[j].y);
      if (finite(d)) velocity_[j] = 0.5f * velocity_[j] + 0.5f * d;
    }
  }
  // Bone lengths from frames where both ends were observed.
  const auto& bones = pose_bones();
  if (bone_len_.size() != bones.size()) bone_len_.assign(bones.size(), 0.0f);
  for (std::size_t b = 0; b < bones.size(); ++b) {
    const auto [i, k] = bones[b];
    if (i >= static_cast<int>(J) || k >= static_cast<int>(J) || !observed[i] || !observed[k]) continue;
    const float len = std::hypot(points[i].x - points[k].x, points[i].y - points[k].y);
    if (!std::isfinite(len)) continue;
    bone_len_[b] = bone_len_[b] > 0 ? (1 - options_.bone_ema) * bone_len_[b] + options_.bone_ema * len
                                    : len;
  }
  prev_ = points;
}

void OcclusionCompleter::check_appearance(const std::vector<cv::Point3f>& points,
                                          const cv::Mat& gray, std::vector<std::uint8_t>& observed) {
  const int J = static_cast<int>(points.size());
  if (static_cast<int>(templates_.size()) != J) templates_.assign(J, cv::Mat());
  const float size = prev_.empty() ? 0.0f : person_size();
  const int r0 = static_cast<int>(std::lround(0.03f * size));
  // Small people: a patch of a few pixels is texture noise, and the check then hides more
  // visible joints than occluders (OcclusionOptions::appearance_min_radius).
  if (r0 < options_.appearance_min_radius) return;
  const int r = std::clamp(r0, 2, 8);
  const cv::Size patch_size(2 * r + 1, 2 * r + 1);
  // The joint may sit a pixel or two off where it sat: search a window around it.
  const int m = std::max(1, r / 2);
  const cv::Size window(patch_size.width + 2 * m, patch_size.height + 2 * m);
  for (int j = 0; j < J; ++j) {
    if (!observed[j]) continue;
    const cv::Point2f at(points[j].x, points[j].y);
    cv::Mat& tpl = templates_[j];
    if (tpl.size() != patch_size) {  // first sighting, or the person changed scale
      cv::getRectSubPix(gray, patch_size, at, tpl, CV_32F);
      continue;
    }
    cv::Mat area, scores;
    cv::getRectSubPix(gray, window, at, area, CV_32F);
    cv::matchTemplate(area, tpl, scores, cv::TM_SQDIFF);
    double best = 0;
    cv::Point best_at;
    cv::minMaxLoc(scores, &best, nullptr, &best_at, nullptr);
    const double rms = std::sqrt(std::max(0.0, best) / patch_size.area());
    if (rms > options_.appearance_threshold) {
      observed[j] = 0;  // something else is there now
      continue;
    }
    const cv::Mat patch = area(cv::Rect(best_at, patch_size));
    cv::addWeighted(tpl, 1.0 - options_.template_ema, patch, options_.template_ema, 0.0, tpl);
  }
}

void OcclusionCompleter::complete(std::vector<cv::Point3f>& points,
                                  const std::vector<float>& visibility,
                                  const std::vector<float>& presence, const FlowField* flow,
                                  cv::Size image_size, std::vector<std::uint8_t>& inferred,
                                  std::vector<float>& confidence, const cv::Mat* gray) {
  const int J = static_cast<int>(points.size());
  if (static_cast<int>(visibility.size()) != J || static_cast<int>(presence.size()) != J)
    throw Error("OcclusionCompleter: points, visibility and presence differ in length");
  whole_lost_ = 0;
  std::vector<std::uint8_t> observed(J, 0);
  for (int j = 0; j < J; ++j) {
    const cv::Point2f p(points[j].x, points[j].y);
    observed[j] = finite(p) && visibility[j] >= options_.visibility_threshold &&
                  presence[j] >= options_.presence_threshold && inside(p, image_size);
  }
  if (options_.appearance_check && gray && !gray->empty()) {
    if (gray->type() != CV_8UC1) throw UsageError("OcclusionCompleter: gray must be CV_8UC1");
    check_appearance(points, *gray, observed);
  }
  inferred.assign(J, 0);
  confidence.assign(visibility.begin(), visibility.end());

  const bool first = static_cast<int>(prev_.size()) != J;
  if (first) {
    remember(points, observed);
    for (int j = 0; j < J; ++j) {
      age_[j] = observed[j] ? 0 : 1;
      last_conf_[j] = visibility[j];
    }
    return;
  }

  // How the observed joints moved since the last frame.
  std::vector<cv::Point2f> disp(J, {0, 0});
  std::vector<cv::Point2f> observed_disp;
  for (int j = 0; j < J; ++j) {
    if (!observed[j]) continue;
    disp[j] = cv::Point2f(points[j].x - prev_[j].x, points[j].y - prev_[j].y);
    if (finite(disp[j])) observed_disp.push_back(disp[j]);
  }
  const bool any_observed = !observed_disp.empty();
  const cv::Point2f body_disp = any_observed ? median_displacement(observed_disp) : cv::Point2f(0, 0);

  // Multi-source breadth-first search from the observed joints: for every hidden joint, the
  // neighbour it is reached through (its kinematic parent here) and the observed source.
  std::vector<int> via(J, -1), source(J, -1);
  std::vector<int> order;
  std::deque<int> queue;
  for (int j = 0; j < J; ++j)
    if (observed[j]) {
      source[j] = j;
      queue.push_back(j);
    }
  const auto& bones = pose_bones();
  while (!queue.empty()) {
    const int j = queue.front();
    queue.pop_front();
    for (const auto& [a, b] : bones) {
      const int k = a == j ? b : b == j ? a : -1;
      if (k < 0 || k >= J || source[k] >= 0) continue;
      source[k] = source[j];
      via[k] = j;
      order.push_back(k);
      queue.push_back(k);
    }
  }
  for (int j = 0; j < J; ++j)  // joints the bones do not reach (or no observed joint at all)
    if (!observed[j] && source[j] < 0) order.push_back(j);

  const float size = person_size();
  const float sigma = std::max(1.5f, options_.flow_sigma * size);
  for (int j : order) {
    const int age = age_[j] + 1;
    inferred[j] = 1;
    confidence[j] = last_conf_[j] * std::pow(options_.confidence_decay, static_cast<float>(age));
    const cv::Point2f model(points[j].x, points[j].y);
    if (age > options_.max_inferred_frames || !finite(cv::Point2f(prev_[j].x, prev_[j].y)))
      continue;  // too long hidden: the model's guess, flagged
    const cv::Point2f q(prev_[j].x, prev_[j].y);
    cv::Point2f prior;
    if (source[j] >= 0) prior = disp[source[j]];
    else if (any_observed) prior = body_disp;
    else prior = velocity_[j] * std::pow(options_.velocity_damping, static_cast<float>(age));
    bool flow_ok = false;
    const cv::Point2f dflow = flow_displacement(q, flow, &flow_ok);
    float w = 0.0f;
    if (flow_ok) {
      const cv::Point2f e = dflow - prior;
      w = std::exp(-(e.x * e.x + e.y * e.y) / (2 * sigma * sigma));
    }
    const cv::Point2f prop = q + w * dflow + (1 - w) * prior;
    const float gamma = finite(model) ? 1.0f - std::pow(options_.model_keep, static_cast<float>(age)) : 0.0f;
    cv::Point2f p = (1 - gamma) * prop + gamma * (finite(model) ? model : prop);
    // Keep the bone to the joint it hangs from near its running length.
    if (via[j] >= 0) {
      const int b = bone_index(j, via[j]);
      const float ref = b >= 0 ? bone_len_[b] : 0.0f;
      const cv::Point2f anchor(points[via[j]].x, points[via[j]].y);
      const cv::Point2f v = p - anchor;
      const float len = std::hypot(v.x, v.y);
      if (ref > 0 && len > 1e-3f && finite(anchor)) {
        const float lo = ref * (1 - options_.bone_slack), hi = ref * (1 + options_.bone_slack);
        const float target = std::clamp(len, lo, hi);
        p = anchor + v * (target / len);
      }
    }
    points[j].x = p.x;
    points[j].y = p.y;
  }

  remember(points, observed);
  for (int j = 0; j < J; ++j) {
    if (observed[j]) {
      age_[j] = 0;
      last_conf_[j] = visibility[j];
    } else {
      ++age_[j];
    }
  }
}

bool OcclusionCompleter::propagate_all(const FlowField* flow, cv::Size image_size,
                                       std::vector<cv::Point3f>& points,
                                       std::vector<std::uint8_t>& inferred,
                                       std::vector<float>& confidence) {
  (void)image_size;
  points.clear();
  inferred.clear();
  confidence.clear();
  if (prev_.empty() || whole_lost_ >= options_.max_inferred_frames) return false;
  ++whole_lost_;
  const int J = static_cast<int>(prev_.size());
  std::vector<cv::Point2f> dflow(J, {0, 0});
  std::vector<std::uint8_t> ok(J, 0);
  std::vector<cv::Point2f> good;
  for (int j = 0; j < J; ++j) {
    bool f = false;
    dflow[j] = flow_displacement(cv::Point2f(prev_[j].x, prev_[j].y), flow, &f);
    ok[j] = f;
    if (f) good.push_back(dflow[j]);
  }
  // With no observation at all the body's motion is the flow's consensus over its joints.
  const bool have_flow = !good.empty();
  const cv::Point2f body = have_flow ? median_displacement(good) : cv::Point2f(0, 0);
  const float sigma = std::max(1.5f, options_.flow_sigma * person_size());
  points = prev_;
  inferred.assign(J, 1);
  confidence.assign(J, 0.0f);
  for (int j = 0; j < J; ++j) {
    const int age = age_[j] + 1;
    const cv::Point2f cv_prior = velocity_[j] * std::pow(options_.velocity_damping, static_cast<float>(age));
    const cv::Point2f prior = have_flow ? body : cv_prior;
    float w = 0.0f;
    if (ok[j]) {
      const cv::Point2f e = dflow[j] - prior;
      w = std::exp(-(e.x * e.x + e.y * e.y) / (2 * sigma * sigma));
    }
    const cv::Point2f d = w * dflow[j] + (1 - w) * prior;
    points[j].x += d.x;
    points[j].y += d.y;
    confidence[j] = last_conf_[j] * std::pow(options_.confidence_decay, static_cast<float>(age));
  }
  std::vector<std::uint8_t> none(J, 0);
  remember(points, none);
  for (int j = 0; j < J; ++j) ++age_[j];
  return true;
}

}  // namespace oad2d::vision
