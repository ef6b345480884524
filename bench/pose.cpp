// BlazePose benchmarks (Google Benchmark):
//   BM_PoseLandmark/{0,1,2}   landmark model lite / full / heavy on one 256×256 crop
//                             (crop + model + post-processing)
//   BM_PoseLandmarkPeople/N/M N people of one frame: one run each (M 0), batched (M 1),
//                             batched and shared by M workers (M ≥ 2); see below
//   BM_PoseDetector           detector on one 640×480 frame (letterbox + model + decode + NMS)
//   BM_PoseEndToEnd           `oad2d pose` pipeline (run_pose_video: decode, DIS flow, tracking,
//                             occlusion completion, npz/json, overlay.avi) on a 640×480 clip made
//                             from the first frames of vtest.avi, at 2 threads; counter fps
//   BM_PoseStreamFlow/{0,1}   PoseStream on frames already decoded (the analyze front end):
//                             0 = push(frame) computing each frame's DIS flow itself (baseline),
//                             1 = the flow computed ahead on a producer thread (FlowAhead, as
//                             analyze's decoding thread does); counter fps, same frames
//   BM_OcclusionCompletion    the synthetic-occlusion benchmark (occlusion_eval.hpp) on vtest.avi:
//                             landmark error against the clean run without completion (the
//                             model's own output), on the occluded clip with and without flow
//                             completion (counters flow_*, raw_*: *_px, *_pck10, *_missed), and
//                             what completion does on the clean clip (clean_flow_mean_px,
//                             clean_false_inferred); run once
//                             OAD2D_BENCH_APPEARANCE overrides the appearance threshold
// Every benchmark reports the 1-minute load average (counter load1): the machine is shared.
// Models and vtest.avi are looked up as the tests do; a benchmark whose input is missing is
// skipped with a message.
//   bench_pose --benchmark_filter=Landmark --benchmark_min_time=2
// Environment: OAD2D_BENCH_FRAMES (end-to-end clip length, default 120),
//              OAD2D_BENCH_STREAM_VIDEO (BM_PoseStreamFlow's clip, default the 640×480 vtest clip),
//              OAD2D_BENCH_OCC_FRAMES (occlusion clip length, default 200),
//              OAD2D_BENCH_THREADS (network threads, default 2),
//              OAD2D_BENCH_OCC_DUMP (folder: write the three runs' landmarks and the occluders),
//              OAD2D_BENCH_OCC_VIDEO (the occlusion clip, default vtest.avi),
//              OAD2D_BENCH_OCC_MODEL (lite|full|heavy, default full).
#include <benchmark/benchmark.h>

#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <thread>
#include <memory>
#include <string>

#include <opencv2/imgproc.hpp>

#include "oad2d/core/npy.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/vision/blazepose_detector.hpp"
#include "oad2d/vision/blazepose_landmarks.hpp"
#include "oad2d/vision/model_paths.hpp"
#include "oad2d/vision/occlusion_eval.hpp"
#include "oad2d/vision/pose_stream.hpp"
#include "oad2d/vision/pose_video.hpp"
#include "oad2d/vision/video_io.hpp"

namespace ov = oad2d::vision;

namespace {

const char* kVtest = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";

double load1() {
  double l[1] = {0};
  return getloadavg(l, 1) == 1 ? l[0] : -1.0;
}

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

// Intra-op threads of the networks: 2 (the figure the issue asks for) unless
// OAD2D_BENCH_THREADS says otherwise.
int bench_threads() { return env_int("OAD2D_BENCH_THREADS", 2); }

bool models_present(benchmark::State& state) {
  try {
    ov::pose_detector_model_path();
    ov::pose_landmark_model_path(1);
    return true;
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("models not found: ") + e.what()).c_str());
    return false;
  }
}

cv::Mat vtest_frame(int index) {
  ov::VideoReader r(kVtest);
  ov::Frame f;
  for (int i = 0; i <= index && r.next(f); ++i) {
  }
  return f.image.clone();
}

void BM_PoseLandmark(benchmark::State& state) {
  if (!models_present(state)) return;
  ov::PoseLandmarkModelOptions o;
  o.complexity = static_cast<ov::PoseModelComplexity>(state.range(0));
  ov::PoseLandmarkModel model(o);
  oad2d::nn::configure_torch_threads(bench_threads());
  cv::Mat img(480, 640, CV_8UC3);
  cv::randu(img, 0, 255);
  ov::Roi roi;
  roi.x_center = 0.5f;
  roi.y_center = 0.5f;
  roi.width = 300.0f / 640;
  roi.height = 300.0f / 480;
  roi.rotation = 0.2f;
  model.run(img, roi);  // warm-up (allocations, oneDNN primitive cache)
  for (auto _ : state) benchmark::DoNotOptimize(model.run(img, roi));
  state.SetLabel(ov::pose_model_complexity_name(o.complexity));
  state.counters["load1"] = load1();
  state.counters["threads"] = oad2d::nn::torch_threads();
}
BENCHMARK(BM_PoseLandmark)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The full model on N people of one frame, one intra-op thread (the streaming policy):
//   args (N, 0)      N single runs, one after the other (the baseline: what tracking did)
//   args (N, 1)      PoseLandmarkModel::run_batch, 1 worker (batches of ≤ kMaxLandmarkBatch)
//   args (N, W ≥ 2)  run_batch shared by W workers (the default: W = cores)
// Counters: people/s; the cost of each person after the first is (T(N) − T(1)) / (N − 1),
// compared with T(1) in docs/speed.md.
void BM_PoseLandmarkPeople(benchmark::State& state) {
  if (!models_present(state)) return;
  const int people = static_cast<int>(state.range(0));
  const int mode = static_cast<int>(state.range(1));
  oad2d::nn::configure_torch_threads(1);
  ov::PoseLandmarkModelOptions o;
  o.workers = std::max(1, mode);
  ov::PoseLandmarkModel model{o};
  cv::Mat img(480, 640, CV_8UC3);
  cv::randu(img, 0, 255);
  std::vector<ov::Roi> rois;
  for (int k = 0; k < people; ++k) {
    ov::Roi roi;
    roi.x_center = 0.2f + 0.6f * float(k) / float(std::max(1, people - 1));
    roi.y_center = 0.5f;
    roi.width = 160.0f / 640;
    roi.height = 160.0f / 480;
    rois.push_back(roi);
  }
  auto run_all = [&] {
    if (mode > 0) return model.run_batch(img, rois);
    std::vector<ov::PoseLandmarks> out;
    for (const auto& r : rois) out.push_back(model.run(img, r));
    return out;
  };
  run_all();  // warm-up (and the extra workers' executors)
  for (auto _ : state) benchmark::DoNotOptimize(run_all());
  state.SetLabel(mode == 0 ? "one run each" : mode == 1 ? "batched, 1 worker" : "batched, " + std::to_string(mode) + " workers");
  state.SetItemsProcessed(state.iterations() * people);
  state.counters["load1"] = load1();
}
BENCHMARK(BM_PoseLandmarkPeople)
    ->ArgsProduct({{1, 2, 4, 8}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_PoseDetector(benchmark::State& state) {
  if (!models_present(state)) return;
  ov::PoseDetector det;
  oad2d::nn::configure_torch_threads(bench_threads());
  cv::Mat img;
  if (std::filesystem::exists(kVtest)) cv::resize(vtest_frame(0), img, {640, 480});
  else {
    img.create(480, 640, CV_8UC3);
    cv::randu(img, 0, 255);
  }
  det.detect(img);
  for (auto _ : state) benchmark::DoNotOptimize(det.detect(img));
  state.counters["load1"] = load1();
  state.counters["threads"] = oad2d::nn::torch_threads();
}
BENCHMARK(BM_PoseDetector)->Unit(benchmark::kMillisecond)->UseRealTime();

// A 640×480 clip from vtest.avi (resized), written once per process.
std::string clip_640x480(int frames) {
  static std::string path;
  if (!path.empty()) return path;
  const auto dir = std::filesystem::temp_directory_path() / "oad2d_bench_pose";
  std::filesystem::create_directories(dir);
  path = (dir / ("vtest_640x480_" + std::to_string(frames) + ".avi")).string();
  if (std::filesystem::exists(path)) return path;
  ov::VideoReader r(kVtest);
  ov::VideoWriter w(path, r.fps());
  ov::Frame f;
  cv::Mat small;
  for (int i = 0; i < frames && r.next(f); ++i) {
    cv::resize(f.image, small, {640, 480}, 0, 0, cv::INTER_AREA);
    w.write(small);
  }
  w.commit();
  return path;
}

void BM_PoseEndToEnd(benchmark::State& state) {
  if (!models_present(state)) return;
  if (!std::filesystem::exists(kVtest)) {
    state.SkipWithError("vtest.avi not installed (opencv-doc)");
    return;
  }
  oad2d::nn::configure_torch_threads(bench_threads());
  const int frames = env_int("OAD2D_BENCH_FRAMES", 120);
  const std::string clip = clip_640x480(frames);
  const auto out = std::filesystem::temp_directory_path() / "oad2d_bench_pose" / "out";
  ov::PoseVideoSummary s;
  for (auto _ : state) {
    ov::PoseVideoOptions o;
    o.input = clip;
    o.out_dir = out.string();
    o.progress = false;
    o.threads = bench_threads();
    s = ov::run_pose_video(o);
  }
  state.counters["fps"] = s.fps;
  state.counters["frames"] = static_cast<double>(s.frames);
  state.counters["people"] = s.people;
  state.counters["model_s"] = s.model_seconds;
  state.counters["flow_s"] = s.flow_seconds;
  state.counters["detector_runs"] = static_cast<double>(s.tracker.detector_runs);
  state.counters["landmark_runs"] = static_cast<double>(s.tracker.landmark_runs);
  state.counters["load1"] = load1();
  state.counters["threads"] = oad2d::nn::torch_threads();
}
BENCHMARK(BM_PoseEndToEnd)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

void BM_PoseStreamFlow(benchmark::State& state) {
  if (!models_present(state)) return;
  const bool ahead = state.range(0) == 1;
  const char* video_env = std::getenv("OAD2D_BENCH_STREAM_VIDEO");
  std::string video = video_env && *video_env ? video_env : "";
  if (video.empty()) {
    if (!std::filesystem::exists(kVtest)) {
      state.SkipWithError("vtest.avi not installed (opencv-doc)");
      return;
    }
    video = clip_640x480(env_int("OAD2D_BENCH_FRAMES", 120));
  }
  std::vector<ov::Frame> frames;
  {
    ov::VideoReader r(video);
    ov::Frame f;
    while (static_cast<int>(frames.size()) < env_int("OAD2D_BENCH_FRAMES", 120) && r.next(f)) {
      frames.push_back(f);
      f = ov::Frame{};
    }
  }
  ov::PoseVideoOptions o;
  o.threads = bench_threads();
  o.progress = false;
  const auto n = frames.size();
  for (auto _ : state) {
    state.PauseTiming();
    ov::PoseStream stream(o);  // model loading is not what is measured
    state.ResumeTiming();
    if (!ahead) {
      for (const auto& f : frames) benchmark::DoNotOptimize(stream.push(f));
      continue;
    }
    std::vector<ov::FlowField> flows(n);
    std::vector<double> seconds(n);
    std::mutex m;
    std::condition_variable cv_ready;
    std::size_t ready = 0;
    std::thread producer([&] {
      ov::FlowAhead flow_ahead(o);
      for (std::size_t i = 0; i < n; ++i) {
        double s = 0;
        ov::FlowField fl = flow_ahead.next(frames[i], s);
        std::lock_guard<std::mutex> lock(m);
        flows[i] = std::move(fl);
        seconds[i] = s;
        ready = i + 1;
        cv_ready.notify_one();
      }
    });
    for (std::size_t i = 0; i < n; ++i) {
      {
        std::unique_lock<std::mutex> lock(m);
        cv_ready.wait(lock, [&] { return ready > i; });
      }
      benchmark::DoNotOptimize(stream.push(frames[i], std::move(flows[i]), seconds[i]));
    }
    producer.join();
  }
  state.SetLabel(ahead ? "flow ahead" : "flow inline");
  state.counters["fps"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["frames"] = static_cast<double>(n);
  state.counters["load1"] = load1();
  state.counters["threads"] = oad2d::nn::torch_threads();
}
BENCHMARK(BM_PoseStreamFlow)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(2);

void BM_OcclusionCompletion(benchmark::State& state) {
  if (!models_present(state)) return;
  const char* video_env = std::getenv("OAD2D_BENCH_OCC_VIDEO");
  const std::string video = video_env && *video_env ? video_env : kVtest;
  if (!std::filesystem::exists(video)) {
    state.SkipWithError((video + " not found (vtest.avi: opencv-doc)").c_str());
    return;
  }
  oad2d::nn::configure_torch_threads(bench_threads());
  const int frames = env_int("OAD2D_BENCH_OCC_FRAMES", 200);
  const char* model_env = std::getenv("OAD2D_BENCH_OCC_MODEL");
  const ov::PoseModelComplexity model =
      model_env && *model_env ? ov::parse_pose_model_complexity(model_env) : ov::PoseModelComplexity::Full;
  ov::OcclusionErrorStats with, without, clean_with;
  std::int64_t clean_people = 0, clean_records = 0;
  double false_inferred = 0;  // visible joints of the clean video that completion flagged
  for (auto _ : state) {
    auto run = [&](bool complete, const ov::OccluderPlan* plan) {
      std::vector<ov::PoseRecord> records;
      ov::PoseVideoOptions o;
      o.input = video;
      o.model = model;
      o.max_frames = frames;
      o.progress = false;
      o.records_out = &records;
      o.threads = bench_threads();
      o.tracker.complete_occlusions = complete;
      if (const char* t = std::getenv("OAD2D_BENCH_APPEARANCE"); t && *t)
        o.tracker.occlusion.appearance_threshold = static_cast<float>(std::atof(t));
      if (plan) o.frame_hook = [plan](ov::Frame& f) { ov::paste_occluders(f.image, *plan, f.index); };
      const auto s = ov::run_pose_video(o);
      if (!plan && !complete) clean_people = s.people;
      return records;
    };
    // The reference is the model's own output on the clean clip (smoothed, not completed).
    const auto clean = run(false, nullptr);
    clean_records = static_cast<std::int64_t>(clean.size());
    const ov::OccluderPlan plan = ov::plan_occluders(clean);
    const auto clean_completed = run(true, nullptr);
    const auto completed = run(true, &plan), raw = run(false, &plan);
    with = ov::occlusion_error(clean, completed, plan);
    without = ov::occlusion_error(clean, raw, plan);
    clean_with = ov::occlusion_error(clean, clean_completed, plan);
    std::int64_t vis = 0, flagged = 0;
    for (const auto& r : clean_completed)
      for (std::size_t j = 0; j < r.visibility.size(); ++j)
        if (r.observed && r.visibility[j] >= 0.5f) {
          ++vis;
          flagged += r.inferred[j] ? 1 : 0;
        }
    false_inferred = vis > 0 ? static_cast<double>(flagged) / vis : 0.0;
    if (const char* dump = std::getenv("OAD2D_BENCH_OCC_DUMP"); dump && *dump) {
      ov::PoseRunInfo info;
      ov::write_pose_outputs(std::string(dump) + "/clean", clean, info);
      ov::write_pose_outputs(std::string(dump) + "/clean_flow", clean_completed, info);
      ov::write_pose_outputs(std::string(dump) + "/flow", completed, info);
      ov::write_pose_outputs(std::string(dump) + "/raw", raw, info);
      std::vector<std::int64_t> rows;  // frame, x, y, w, h
      for (const auto& [f, rects] : plan.rects)
        for (const auto& r : rects) rows.insert(rows.end(), {f, r.x, r.y, r.width, r.height});
      oad2d::npy::save(std::string(dump) + "/occluders.npy",
                       oad2d::Array::from<std::int64_t>({static_cast<std::int64_t>(rows.size() / 5), 5}, rows));
    }
  }
  // Completion on the clean clip: how much it moves joints nobody hid (same joints as scored
  // under the occluders, so the figure is comparable) and how often it fires.
  state.counters["clean_flow_mean_px"] = clean_with.mean_px;
  state.counters["clean_false_inferred"] = false_inferred;
  state.counters["clean_people"] = static_cast<double>(clean_people);
  state.counters["clean_poses"] = static_cast<double>(clean_records);
  state.counters["occluded_persons"] = static_cast<double>(with.persons);
  state.counters["occluded_joints"] = static_cast<double>(with.joints);
  state.counters["flow_mean_px"] = with.mean_px;
  state.counters["flow_median_px"] = with.median_px;
  state.counters["flow_pck10"] = with.pck10;
  state.counters["flow_missed"] = static_cast<double>(with.missed);
  state.counters["raw_mean_px"] = without.mean_px;
  state.counters["raw_median_px"] = without.median_px;
  state.counters["raw_pck10"] = without.pck10;
  state.counters["raw_missed"] = static_cast<double>(without.missed);
  state.counters["flow_all_joints_px"] = with.all_joints_mean_px;
  state.counters["raw_all_joints_px"] = without.all_joints_mean_px;
  state.counters["load1"] = load1();
  state.SetLabel(std::filesystem::path(video).filename().string() + " " + ov::pose_model_complexity_name(model));
}
BENCHMARK(BM_OcclusionCompletion)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
