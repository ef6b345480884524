// `oad2d train-detector` (contract in detector_train.hpp).
#include "oad2d/train/detector_train.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>

#include <spdlog/spdlog.h>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/model_dir.hpp"
#include "oad2d/core/motion.hpp"
#include "oad2d/core/version.hpp"
#include "oad2d/datasets/humanml3d_dataset.hpp"
#include "oad2d/detect/classes.hpp"
#include "oad2d/detect/detector.hpp"
#include "oad2d/detect/window_describer.hpp"
#include "oad2d/eval/classification.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/motion/humanml3d_io.hpp"
#include "oad2d/motion/windows.hpp"
#include "oad2d/nn/checkpoint.hpp"
#include "oad2d/nn/distributed.hpp"
#include "oad2d/skeleton/joint_sets.hpp"
#include "oad2d/train/detector_corpus.hpp"

namespace fs = std::filesystem;

namespace oad2d::detect {

namespace {

struct Window {
  std::size_t clip;
  std::int64_t begin, end;
  int cls;
  std::string generated;
  std::vector<std::string> references;
};

struct Split {
  std::vector<CorpusClip> clips;
  std::vector<motion::Features> features;
  std::vector<std::vector<int>> rows;
  std::vector<Window> windows;
};

std::vector<bool> abnormal_flags() {
  std::vector<bool> a;
  for (const auto& c : all_classes()) a.push_back(c.abnormal);
  return a;
}

Split load_split(const TrainDetectorTask& t, const std::string& split) {
  Split s;
  s.clips = read_corpus(t.data_dir, split);
  if (t.max_clips > 0 && static_cast<std::int64_t>(s.clips.size()) > t.max_clips) s.clips.resize(static_cast<std::size_t>(t.max_clips));
  const auto abn = abnormal_flags();
  const auto rows_of = [](double x) { return static_cast<std::int64_t>(std::llround(x * motion::kMotionFps)); };
  for (std::size_t i = 0; i < s.clips.size(); ++i) {
    const auto& c = s.clips[i];
    s.features.push_back(motion::load_features_npy(c.features_path));
    const auto& f = s.features.back();
    s.rows.push_back(row_classes(c, f.frames));
    if (f.frames < rows_of(t.min_window_s)) continue;  // too short to judge: the detector refuses it too
    const auto captions = datasets::read_captions((fs::path(t.data_dir) / "texts" / (c.id + ".txt")).string());
    for (const auto& [b, e] : plan_windows(f.frames, rows_of(t.window_s), rows_of(t.stride_s), rows_of(t.min_window_s))) {
      Window w{i, b, e, window_class(s.rows.back(), b, e, abn), "", {}};
      // Reference captions: the segment caption that covers most of the window for chains,
      // else the whole-clip captions.
      double best = 0;
      std::vector<std::string> seg;
      std::vector<std::string> whole;
      for (const auto& cap : captions) {
        if (cap.whole_clip()) {
          whole.push_back(cap.text);
          continue;
        }
        const double ov = std::min(cap.end, e / motion::kMotionFps) - std::max(cap.start, b / motion::kMotionFps);
        if (ov > best + 1e-9) {
          best = ov;
          seg = {cap.text};
        } else if (std::abs(ov - best) <= 1e-9 && ov > 0) {
          seg.push_back(cap.text);
        }
      }
      const bool chained = c.segments.size() > 1;
      w.references = chained && !seg.empty() ? seg : whole;
      s.windows.push_back(std::move(w));
    }
  }
  return s;
}

// Synthesised "stand" clips (detector_train.hpp), appended to a split.
void add_idle_clips(Split& s, const TrainDetectorTask& t, int count, std::uint64_t seed, const std::string& prefix) {
  if (count <= 0) return;
  datasets::HumanML3DDataset ds(t.data_dir);
  std::vector<std::size_t> sources;
  for (std::size_t i = 0; i < s.clips.size(); ++i) {
    const auto& c = s.clips[i];
    if (c.label != "normal" || c.segments.size() > 1 || c.cls == "sit_down" || c.cls == "stand_up") continue;
    sources.push_back(i);
  }
  if (sources.empty()) return;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  auto U = [&](double a, double b) { return a + (b - a) * u(rng); };
  const auto names = class_names();
  const int stand = static_cast<int>(std::find(names.begin(), names.end(), "stand") - names.begin());
  const auto rows_of = [](double x) { return static_cast<std::int64_t>(std::llround(x * motion::kMotionFps)); };
  int made = 0;
  for (int tries = 0; made < count && tries < 20 * count; ++tries) {
    const auto& src = s.clips[sources[static_cast<std::size_t>(rng() % sources.size())]];
    const Motion j0 = ds.joints(src.id);
    if (j0.frames() < 1 || j0.joint(0, 0)[1] < 0.8f) continue;  // starts seated or crouched
    const int T = static_cast<int>(U(41, 101));
    const double a_lat = U(0.015, 0.05), f_lat = U(0.15, 0.6), p_lat = U(0, 6.283);
    const double a_fb = U(0.003, 0.015), f_fb = U(0.1, 0.4), p_fb = U(0, 6.283);
    double arm[4][3], farm[4], parm[4];
    for (int k = 0; k < 4; ++k) {
      for (double& v : arm[k]) v = U(-0.03, 0.03);
      farm[k] = U(0.1, 0.5);
      parm[k] = U(0, 6.283);
    }
    Motion m;
    m.fps = motion::kMotionFps;
    m.joint_set = "humanml3d22";
    m.num_joints = skeleton::kHumanML3DJoints;
    m.positions.resize(static_cast<std::size_t>(T) * skeleton::kHumanML3DJoints * 3);
    for (int f = 0; f < T; ++f) {
      const double tt = f / motion::kMotionFps;
      const double lat = a_lat * std::sin(6.283185 * f_lat * tt + p_lat);
      const double fb = a_fb * std::sin(6.283185 * f_fb * tt + p_fb);
      for (int jn = 0; jn < skeleton::kHumanML3DJoints; ++jn) {
        const float* p0 = j0.joint(0, jn);
        // Feet stay planted, knees move half as far as the body above them.
        const double w = (jn == 7 || jn == 8 || jn == 10 || jn == 11) ? 0.0 : (jn == 4 || jn == 5) ? 0.5 : 1.0;
        double x = p0[0] + w * lat, y = p0[1], z = p0[2] + w * fb;
        const int ak = jn == 18 ? 0 : jn == 19 ? 1 : jn == 20 ? 2 : jn == 21 ? 3 : -1;  // elbows, wrists
        if (ak >= 0) {
          const double sN = std::sin(6.283185 * farm[ak] * tt + parm[ak]);
          x += arm[ak][0] * sN;
          y += arm[ak][1] * sN;
          z += arm[ak][2] * sN;
        }
        float* q = m.joint(f, jn);
        q[0] = static_cast<float>(x);
        q[1] = static_cast<float>(y);
        q[2] = static_cast<float>(z);
      }
    }
    motion::Features feat;
    try {
      feat = motion::compute_features(m);
    } catch (const InputError&) {
      continue;
    }
    CorpusClip c;
    c.id = prefix + std::to_string(made);
    c.cls = "stand";
    c.label = "normal";
    c.split = s.clips.empty() ? "" : s.clips.front().split;
    const std::size_t idx = s.clips.size();
    s.clips.push_back(c);
    s.rows.emplace_back(static_cast<std::size_t>(feat.frames), stand);
    for (const auto& [b, e] : plan_windows(feat.frames, rows_of(t.window_s), rows_of(t.stride_s), rows_of(t.min_window_s))) {
      Window w{idx, b, e, stand, "", {"a person stands still", "someone stands in place and shifts their weight",
                                      "the person stands and sways slightly"}};
      s.windows.push_back(std::move(w));
    }
    s.features.push_back(std::move(feat));
    ++made;
  }
}

// Binary macro F1 of clip decisions at threshold th.
double macro_f1_at(const std::vector<double>& p, const std::vector<std::string>& y, double th) {
  std::vector<std::string> pred;
  for (double v : p) pred.push_back(v >= th ? "abnormal" : "normal");
  return eval::classification_report(y, pred).macro_avg.f1;
}

double tune_threshold(const std::vector<double>& p, const std::vector<std::string>& y) {
  double best_th = 0.5, best = -1;
  for (int k = 0; k <= 12; ++k) {
    const double th = 0.2 + 0.05 * k;
    const double f = macro_f1_at(p, y, th);
    if (f > best + 1e-12 || (std::abs(f - best) <= 1e-12 && std::abs(th - 0.5) < std::abs(best_th - 0.5))) {
      best = f;
      best_th = th;
    }
  }
  return best_th;
}

// Clip-level p_abnormal = max over its windows.
std::vector<double> clip_scores(const Split& s, const std::vector<std::vector<double>>& window_probs) {
  const auto abn = abnormal_flags();
  std::vector<double> out(s.clips.size(), 0.0);
  for (std::size_t i = 0; i < s.windows.size(); ++i) {
    double pa = 0;
    for (std::size_t c = 0; c < abn.size(); ++c)
      if (abn[c]) pa += window_probs[i][c];
    out[s.windows[i].clip] = std::max(out[s.windows[i].clip], pa);
  }
  return out;
}

nlohmann::json val_metrics(const Split& s, const std::vector<std::vector<double>>& probs, double th) {
  const auto names = class_names();
  std::vector<std::string> yt, yp;
  for (std::size_t i = 0; i < s.windows.size(); ++i) {
    yt.push_back(names[static_cast<std::size_t>(s.windows[i].cls)]);
    yp.push_back(names[static_cast<std::size_t>(std::max_element(probs[i].begin(), probs[i].end()) - probs[i].begin())]);
  }
  const auto sc = clip_scores(s, probs);
  std::vector<std::string> ct, cp;
  for (std::size_t i = 0; i < s.clips.size(); ++i) {
    ct.push_back(s.clips[i].label);
    cp.push_back(sc[i] >= th ? "abnormal" : "normal");
  }
  const auto wr = eval::classification_report(yt, yp);
  const auto cr = eval::classification_report(ct, cp);
  return {{"windows", s.windows.size()},
          {"window_class_accuracy", wr.accuracy},
          {"window_class_macro_f1", wr.macro_avg.f1},
          {"clips", s.clips.size()},
          {"clip_binary", eval::report_json(cr)}};
}

nlohmann::json data_info(const TrainDetectorTask& t, const Split& tr, const Split& va) {
  nlohmann::json d = {{"dir", t.data_dir}, {"idle_clips", t.idle_clips}, {"train_clips", tr.clips.size()}, {"train_windows", tr.windows.size()},
                      {"val_clips", va.clips.size()}, {"val_windows", va.windows.size()}};
  const auto meta = (fs::path(t.data_dir) / "meta.json").string();
  if (fs::exists(meta)) {
    try {
      const auto m = nlohmann::json::parse(read_file(meta));
      for (const char* k : {"generator", "seed", "clips", "version"})
        if (m.contains(k)) d[k] = m[k];
    } catch (const nlohmann::json::exception&) {
    }
  }
  return d;
}

}  // namespace

nlohmann::json train_detector(const TrainDetectorTask& t) {
  const auto t0 = std::chrono::steady_clock::now();
  if (t.text_out.empty() && t.visual_out.empty()) throw UsageError("train-detector: nothing to train (give --text-out and/or --visual-out)");
  if (t.descriptions != "generated" && t.descriptions != "reference" && t.descriptions != "mixed")
    throw UsageError("train-detector: --descriptions must be generated, reference or mixed");
  Split tr = load_split(t, "train"), va = load_split(t, "val");
  if (tr.windows.empty()) throw InputError(t.data_dir, "no training windows (empty train split?)");
  add_idle_clips(tr, t, t.idle_clips, t.seed * 7919 + 1, "stand-train-");
  add_idle_clips(va, t, (t.idle_clips + 15) / 16, t.seed * 7919 + 2, "stand-val-");
  spdlog::info("train-detector: {} train clips ({} windows), {} val clips ({} windows)", tr.clips.size(),
               tr.windows.size(), va.clips.size(), va.windows.size());
  const std::string m2t_dir = t.m2t_dir.empty() ? oad2d::model_dir("m2t") : t.m2t_dir;
  const std::string vq_dir = t.vqvae_dir.empty() ? oad2d::model_dir("vqvae") : t.vqvae_dir;
  const nlohmann::json window = {{"window_s", t.window_s}, {"stride_s", t.stride_s}, {"min_window_s", t.min_window_s}};
  const auto names = class_names();
  nlohmann::json result = nlohmann::json::object();
  // Under torchrun's environment only the visual classifier is data-parallel; rank 0 alone
  // trains the (seconds-long) text classifier and writes every file. The ranks join here so
  // that the others wait for rank 0 in the first collective (OAD2D_DIST_TIMEOUT), not in the
  // rendezvous (OAD2D_DIST_CONNECT_TIMEOUT).
  const nn::DistEnv dist = nn::dist_env_from();
  const bool writer = dist.rank == 0;
  if (dist.distributed() && !t.visual_out.empty())
    nn::join_run("train-detector", {{"data", t.data_dir}, {"train_clips", tr.clips.size()}, {"visual", t.visual.to_json()}});

  if (!t.text_out.empty() && writer) {
    const bool use_generated = t.descriptions != "reference";
    const bool m2t_present = fs::exists(fs::path(m2t_dir) / "model.pt");
    if (use_generated && !m2t_present)
      throw InputError((fs::path(m2t_dir) / "model.pt").string(),
                       "no M2T model to generate descriptions with (train one, or use --descriptions reference)");
    nlohmann::json describer_info;
    if (m2t_present) {
      const auto d = WindowDescriber::load(m2t_dir, vq_dir);
      describer_info = d.info();
      for (Split* s : {&tr, &va}) {
        std::vector<WindowDescriber::Request> req;
        for (const auto& w : s->windows) req.push_back({&s->features[w.clip], w.begin, w.end});
        spdlog::info("train-detector: describing {} windows", req.size());
        const auto t_describe = std::chrono::steady_clock::now();
        const auto out = d.describe_many(req);
        spdlog::info("train-detector: described in {:.1f} s",
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t_describe).count());
        for (std::size_t i = 0; i < out.size(); ++i) s->windows[i].generated = out[i].text;
      }
    }
    std::vector<std::string> xs, ys, cx, cy;
    for (const auto& w : tr.windows) {
      if (use_generated) {
        xs.push_back(w.generated);
        ys.push_back(names[static_cast<std::size_t>(w.cls)]);
      }
      if (t.descriptions != "generated")
        for (const auto& r : w.references) {
          xs.push_back(r);
          ys.push_back(names[static_cast<std::size_t>(w.cls)]);
        }
    }
    for (const auto& w : va.windows) {
      if (m2t_present) {
        cx.push_back(w.generated);
        cy.push_back(names[static_cast<std::size_t>(w.cls)]);
      } else if (!w.references.empty()) {
        cx.push_back(w.references.front());
        cy.push_back(names[static_cast<std::size_t>(w.cls)]);
      }
    }
    auto model = TextClassifier::train(xs, ys, names, t.text, cx, cy);
    // Validation scores on what the detector will see (generated, else reference captions).
    std::vector<std::vector<double>> vp;
    for (const auto& w : va.windows)
      vp.push_back(model.predict_proba(m2t_present ? w.generated : (w.references.empty() ? "" : w.references.front())));
    std::vector<std::string> vy;
    for (const auto& c : va.clips) vy.push_back(c.label);
    const double th = va.clips.empty() ? 0.5 : tune_threshold(clip_scores(va, vp), vy);
    fs::create_directories(t.text_out);
    model.save((fs::path(t.text_out) / "text_model.json").string());
    // Few-shot pool: up to 40 windows per class, seeded.
    std::mt19937_64 rng(t.seed);
    std::map<int, std::vector<std::size_t>> by_class;
    for (std::size_t i = 0; i < tr.windows.size(); ++i) by_class[tr.windows[i].cls].push_back(i);
    nlohmann::json pool = nlohmann::json::array();
    for (auto& [c, idx] : by_class) {
      std::shuffle(idx.begin(), idx.end(), rng);
      for (std::size_t k = 0; k < idx.size() && k < 40; ++k) {
        const auto& w = tr.windows[idx[k]];
        const std::string text = use_generated ? w.generated : (w.references.empty() ? "" : w.references.front());
        if (text.empty()) continue;
        const bool abn = all_classes()[static_cast<std::size_t>(c)].abnormal;
        pool.push_back({{"descriptions", {{{"start_s", w.begin / motion::kMotionFps}, {"end_s", w.end / motion::kMotionFps}, {"text", text}}}},
                        {"label", abn ? "abnormal" : "normal"},
                        {"condition", abn ? names[static_cast<std::size_t>(c)] : ""}});
      }
    }
    write_file_atomic((fs::path(t.text_out) / "examples.json").string(), pool.dump(1) + "\n");
    nlohmann::json meta = {{"format", "oad2d-detector-text"},
                           {"version", 1},
                           {"oad2d_version", OAD2D_VERSION},
                           {"config", t.text.to_json()},
                           {"description_source", t.descriptions},
                           {"window", window},
                           {"threshold", th},
                           {"temperature", model.temperature()},
                           {"vocabulary_size", model.vocabulary_size()},
                           {"training_documents", xs.size()},
                           {"seed", t.seed},
                           {"classes", names},
                           {"data", data_info(t, tr, va)},
                           {"describer", describer_info},
                           {"metrics", {{"val", val_metrics(va, vp, th)}}},
                           {"model_file", {{"bytes", nn::file_info((fs::path(t.text_out) / "text_model.json").string()).bytes},
                                           {"crc32", nn::file_info((fs::path(t.text_out) / "text_model.json").string()).crc32}}},
                           {"command_line", t.command_line}};
    meta["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_file_atomic((fs::path(t.text_out) / "meta.json").string(), meta.dump(2) + "\n");
    spdlog::info("train-detector: text classifier → {} (val window accuracy {:.3f}, threshold {:.2f})", t.text_out,
                 meta["metrics"]["val"]["window_class_accuracy"].get<double>(), th);
    result["text"] = meta;
  }

  if (!t.visual_out.empty()) {
    const auto t1 = std::chrono::steady_clock::now();
    auto clips_of = [](const Split& s) {
      std::vector<LabelledClip> out;
      for (std::size_t i = 0; i < s.clips.size(); ++i) out.push_back({s.clips[i].id, s.features[i], s.rows[i]});
      return out;
    };
    datasets::HumanML3DDataset ds(t.data_dir);
    auto cfg = t.visual;
    cfg.window_rows = static_cast<int>(std::llround(t.window_s * motion::kMotionFps));
    cfg.min_window_rows = static_cast<int>(std::llround(t.min_window_s * motion::kMotionFps));
    nlohmann::json log;
    VisualTrainCheckpoint ckpt;
    ckpt.path = (fs::path(t.visual_out) / "checkpoint.pt").string();
    ckpt.resume = t.resume;
    ckpt.kill_after_step = t.kill_after_step;
    if (writer) fs::create_directories(t.visual_out);
    if (!t.resume && writer && nn::checkpoint_exists(ckpt.path))
      spdlog::warn("train-detector: {} exists; starting afresh (pass --resume to continue it)", ckpt.path);
    auto model = VisualClassifier::train(clips_of(tr), clips_of(va), names, abnormal_flags(), ds.mean(), ds.std(), cfg,
                                         t.progress, &log, ckpt);
    if (!writer) return result;
    std::vector<motion::Features> vw;
    for (const auto& w : va.windows) vw.push_back(motion::slice_frames(va.features[w.clip], {w.begin, w.end}));
    const auto vp = model.predict_proba(vw);
    std::vector<std::string> vy;
    for (const auto& c : va.clips) vy.push_back(c.label);
    const double th = va.clips.empty() ? 0.5 : tune_threshold(clip_scores(va, vp), vy);
    fs::create_directories(t.visual_out);
    const std::string file = (fs::path(t.visual_out) / "visual_model.pt").string();
    model.save(file, {{"seed", cfg.seed}});
    const auto fi = nn::file_info(file);
    nlohmann::json meta = {{"format", "oad2d-detector-visual"},
                           {"version", 1},
                           {"oad2d_version", OAD2D_VERSION},
                           {"config", cfg.to_json()},
                           {"window", window},
                           {"threshold", th},
                           {"temperature", model.temperature()},
                           {"parameters", model.parameter_count()},
                           {"seed", cfg.seed},
                           {"classes", names},
                           {"data", data_info(t, tr, va)},
                           {"metrics", {{"val", val_metrics(va, vp, th)}}},
                           {"train_log", log},
                           {"model_file", {{"bytes", fi.bytes}, {"crc32", fi.crc32}}},
                           {"command_line", t.command_line}};
    meta["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    write_file_atomic((fs::path(t.visual_out) / "meta.json").string(), meta.dump(2) + "\n");
    if (!t.keep_checkpoint) fs::remove(ckpt.path);
    spdlog::info("train-detector: visual classifier → {} (val window accuracy {:.3f}, threshold {:.2f})", t.visual_out,
                 meta["metrics"]["val"]["window_class_accuracy"].get<double>(), th);
    result["visual"] = meta;
  }
  return result;
}

}  // namespace oad2d::detect
