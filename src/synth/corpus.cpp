// Synthetic corpus writer (contract in corpus.hpp).
#include "oad2d/synth/corpus.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/npy.hpp"
#include "oad2d/core/progress.hpp"
#include "oad2d/core/runtime.hpp"
#include "oad2d/core/version.hpp"
#include "oad2d/datasets/humanml3d_dataset.hpp"
#include "oad2d/datasets/ntu_skeleton.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/motion/humanml3d_io.hpp"
#include "oad2d/skeleton/joint_sets.hpp"
#include "oad2d/synth/ntu_export.hpp"

namespace oad2d::synth {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kDim = motion::kFeatureDim;
constexpr std::uint64_t kAuxStream = 0xA5A5F00DC0FFEE11ULL;  // NTU camera, occlusion
constexpr std::uint64_t kSplitStream = 0x51D5C0DE5EEDULL;

struct ClipResult {
  std::string id, split, label_line;
  std::int64_t frames = 0;
  bool abnormal = false, chained = false;
  int floor_fixes = 0;
  ActionId action = ActionId::Walk;
  std::vector<double> sum, sum_sq;
};

json segment_json(const SegmentLabel& s) {
  const ActionInfo& a = action_info(s.action);
  return {{"class", a.name}, {"label", a.abnormal ? "abnormal" : "normal"},
          {"start", s.start}, {"end", s.end}, {"main", s.main}};
}

void check_options(const CorpusOptions& o) {
  if (o.out.empty()) throw UsageError("synth-motion: --out is required");
  if (o.clips < 1) throw UsageError("synth-motion: --clips must be at least 1");
  if (o.clips > 899999) throw UsageError("synth-motion: at most 899999 clips");
  if (!(o.train >= 0 && o.val >= 0 && o.train + o.val <= 1))
    throw UsageError("synth-motion: split fractions must be in [0,1] and sum to at most 1");
  if (o.generator.max_frames < 40) throw UsageError("synth-motion: max frames must be at least 40");
  if (!(o.generator.knee_fall_share >= 0 && o.generator.knee_fall_share <= 1))
    throw UsageError("synth-motion: --knee-falls must be in [0, 1]");
  if (!(o.generator.chain_probability >= 0 && o.generator.chain_probability <= 1))
    throw UsageError("synth-motion: chain probability must be in [0,1]");
}

// Processed (HumanML3D) joints with occlusion spans applied, as an npz of joints + confidence.
void write_occluded(const std::string& path, const Motion& processed, const OcclusionOptions& oo,
                    Rng& rng) {
  Motion m = processed;
  const auto spans = draw_occlusions(m.frames(), std::vector<int>(parents().begin(), parents().end()),
                                     m.fps, oo, rng);
  apply_occlusions(m, spans, oo, rng);
  npz::save(path, {{"joints", motion::joints_to_array(m)},
                   {"confidence", Array::from<float>({m.frames(), m.num_joints}, m.confidence)}});
}

ClipResult make_clip(const CorpusOptions& o, std::int64_t i, datasets::HumanML3DWriter& writer) {
  ClipResult r;
  r.id = clip_id(i);
  r.split = clip_split(o.seed, i, o.train, o.val);
  const SynthClip clip = generate_clip(o.seed, static_cast<std::uint64_t>(i), o.generator);
  const motion::ProcessedMotion pm = motion::process_motion(clip.joints);
  writer.add_clip(r.id, pm.positions, &pm.features, clip.captions);
  const fs::path root(o.out);
  if (o.raw_joints) motion::save_joints_npy((root / "raw_joints" / (r.id + ".npy")).string(), clip.joints);

  Rng aux(clip_seed(o.seed ^ kAuxStream, static_cast<std::uint64_t>(i)));
  if (o.occlusion)
    write_occluded((root / "occluded" / (r.id + ".npz")).string(), pm.positions, o.occlusion_options, aux);
  std::string ntu_file;
  if (o.ntu_export) {
    const KinectCamera cam = draw_kinect_camera(clip.joints, aux);
    NtuExportOptions no;
    no.occlusion = o.occlusion;
    no.occlusion_options = o.occlusion_options;
    datasets::NtuSequence seq = ntu_sequence(clip.joints, cam, clip_seed(o.seed, i) | 1, no, aux);
    const datasets::NtuFileName name = ntu_file_name(static_cast<std::uint64_t>(i), cam.view, clip.action);
    seq.name = name;
    ntu_file = name.str() + ".skeleton";
    datasets::write_ntu_skeleton((root / "nturgb+d_skeletons" / ntu_file).string(), seq);
  }

  const ActionInfo& info = action_info(clip.action);
  json j = {{"id", r.id},
            {"index", i},
            {"class", info.name},
            {"label", clip.abnormal ? "abnormal" : "normal"},
            {"ntu_action", ntu_action_code(clip.action)},
            {"split", r.split},
            {"frames", pm.positions.frames()},
            {"fps", clip.joints.fps},
            {"segments", json::array()}};
  for (const auto& s : clip.segments) j["segments"].push_back(segment_json(s));
  if (!ntu_file.empty()) j["ntu_file"] = ntu_file;
  r.label_line = j.dump();
  r.frames = pm.positions.frames();
  r.abnormal = clip.abnormal;
  r.chained = clip.segments.size() > 1;
  r.floor_fixes = clip.floor_fixes;
  r.action = clip.action;
  r.sum.assign(kDim, 0.0);
  r.sum_sq.assign(kDim, 0.0);
  for (std::int64_t t = 0; t < pm.features.frames; ++t)
    for (int d = 0; d < kDim; ++d) {
      const double v = pm.features.data[t * kDim + d];
      r.sum[d] += v;
      r.sum_sq[d] += v * v;
    }
  return r;
}

json meta_json(const CorpusOptions& o, const CorpusSummary& s) {
  json classes = json::array();
  for (const auto& a : action_catalogue())
    classes.push_back({{"class", a.name}, {"label", a.abnormal ? "abnormal" : "normal"},
                       {"ntu_action", ntu_action_code(a.id)}, {"lookalike", a.lookalike}});
  json gen = {{"fps", o.generator.fps}, {"max_frames", o.generator.max_frames},
              {"chain_probability", o.generator.chain_probability},
              {"knee_fall_share", o.generator.knee_fall_share}};
  if (!o.generator.classes.empty()) {
    json only = json::array();
    for (ActionId a : o.generator.classes) only.push_back(action_info(a).name);
    gen["classes"] = only;
  }
  json m = {{"generator", "oad2d synth-motion"},
            {"version", OAD2D_VERSION},
            {"seed", o.seed},
            {"clips", o.clips},
            {"frames", s.frames},
            {"classes", classes},
            {"options", gen},
            {"splits", s.splits},
            {"ntu_export", o.ntu_export},
            {"raw_joints", o.raw_joints},
            {"occlusion", o.occlusion}};
  if (o.occlusion)
    m["occlusion_options"] = {{"rate", o.occlusion_options.rate},
                              {"min_seconds", o.occlusion_options.min_seconds},
                              {"max_seconds", o.occlusion_options.max_seconds},
                              {"noise_sd", o.occlusion_options.noise_sd},
                              {"chain_probability", o.occlusion_options.chain_probability}};
  return m;
}

}  // namespace

std::string clip_id(std::int64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06lld", static_cast<long long>(index));
  return buf;
}

std::string clip_split(std::uint64_t seed, std::int64_t index, double train, double val) {
  const double u = static_cast<double>(splitmix64(clip_seed(seed ^ kSplitStream, index)) >> 11) * 0x1.0p-53;
  return u < train ? "train" : (u < train + val ? "val" : "test");
}

void humanml3d_mean_std(const std::vector<double>& sum, const std::vector<double>& sum_sq, double n,
                        std::vector<float>& mean, std::vector<float>& std_out) {
  if (sum.size() != static_cast<std::size_t>(kDim) || sum_sq.size() != sum.size() || !(n > 0))
    throw UsageError("humanml3d_mean_std: need 263 sums over at least one frame");
  std::vector<double> m(kDim), sd(kDim);
  for (int d = 0; d < kDim; ++d) {
    m[d] = sum[d] / n;
    sd[d] = std::sqrt(std::max(0.0, sum_sq[d] / n - m[d] * m[d]));
  }
  // HumanML3D cal_mean_variance.py: one std per feature group (joints_num = 22).
  const int J = skeleton::kHumanML3DJoints;
  const int bounds[] = {0, 1, 3, 4, 4 + (J - 1) * 3, 4 + (J - 1) * 9, 4 + (J - 1) * 9 + J * 3, kDim};
  for (int g = 0; g + 1 < static_cast<int>(sizeof bounds / sizeof bounds[0]); ++g) {
    double s = 0;
    for (int d = bounds[g]; d < bounds[g + 1]; ++d) s += sd[d];
    const double avg = s / (bounds[g + 1] - bounds[g]);
    for (int d = bounds[g]; d < bounds[g + 1]; ++d) sd[d] = avg;
  }
  mean.assign(m.begin(), m.end());
  std_out.assign(sd.begin(), sd.end());
}

CorpusSummary write_corpus(const CorpusOptions& o) {
  check_options(o);
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path root(o.out);
  std::error_code ec;
  fs::create_directories(root, ec);
  for (const char* sub : {"raw_joints", "occluded", "nturgb+d_skeletons"}) {
    const bool wanted = (std::string(sub) == "raw_joints" && o.raw_joints) ||
                        (std::string(sub) == "occluded" && o.occlusion) ||
                        (std::string(sub) == "nturgb+d_skeletons" && o.ntu_export);
    if (wanted) fs::create_directories(root / sub, ec);
  }
  datasets::HumanML3DWriter main_writer(o.out);  // creates the HumanML3D folders

  const std::int64_t N = o.clips;
  std::vector<ClipResult> results(static_cast<std::size_t>(N));
  std::atomic<std::int64_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  ProgressBar bar("synth", N, "clips");
  if (!o.progress) bar.set_output(nullptr, false);

  auto worker = [&] {
    datasets::HumanML3DWriter writer(o.out);  // one per thread: its id list is not shared
    for (;;) {
      const std::int64_t i = next.fetch_add(1);
      if (i >= N || failed) return;
      try {
        results[static_cast<std::size_t>(i)] = make_clip(o, i, writer);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
        return;
      }
      bar.advance();
    }
  };
  const int threads = std::max(1, std::min<int>(o.threads > 0 ? o.threads : hardware_threads(),
                                                static_cast<int>(N)));
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  bar.finish();

  // Everything below runs in clip order, so the output does not depend on the thread count.
  CorpusSummary s;
  std::vector<double> sum(kDim, 0.0), sum_sq(kDim, 0.0);
  std::map<std::string, std::vector<std::string>> split_ids;
  std::vector<std::string> all;
  std::string labels;
  for (const auto& r : results) {
    for (int d = 0; d < kDim; ++d) {
      sum[d] += r.sum[d];
      sum_sq[d] += r.sum_sq[d];
    }
    s.frames += r.frames;
    s.abnormal += r.abnormal;
    s.chained += r.chained;
    s.floor_fixes += r.floor_fixes;
    s.per_class[static_cast<int>(r.action)]++;
    split_ids[r.split].push_back(r.id);
    all.push_back(r.id);
    labels += r.label_line + "\n";
  }
  s.clips = N;
  for (const char* name : {"train", "val", "test"}) {
    main_writer.write_split(name, split_ids[name]);
    s.splits[name] = static_cast<std::int64_t>(split_ids[name].size());
  }
  main_writer.write_split("all", all);
  std::vector<float> mean, stdev;
  humanml3d_mean_std(sum, sum_sq, static_cast<double>(s.frames), mean, stdev);
  main_writer.write_mean_std(mean, stdev);
  write_file_atomic((root / "labels.jsonl").string(), labels);
  write_file_atomic((root / "meta.json").string(), meta_json(o, s).dump(2) + "\n");
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace oad2d::synth
