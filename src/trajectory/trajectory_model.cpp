// The trajectory CVAE (network, model folder, inference). Architecture: trajectory.hpp.
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/version.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/nn/checkpoint.hpp"
#include "oad2d/skeleton/joint_sets.hpp"
#include "oad2d/trajectory/cues.hpp"
#include "oad2d/trajectory/pose_features.hpp"
#include "oad2d/trajectory/trajectory.hpp"
#include "oad2d/trajectory/trajectory_net_torch.hpp"

namespace fs = std::filesystem;

namespace oad2d::trajectory {

// ---- config -------------------------------------------------------------------------------------

nlohmann::json TrajectoryConfig::to_json() const {
  return {{"joints", joints},           {"input_dim", input_dim},
          {"embed", embed},             {"context_hidden", context_hidden},
          {"context_layers", context_layers}, {"encoder_hidden", encoder_hidden},
          {"latent", latent},           {"decoder_hidden", decoder_hidden}};
}

TrajectoryConfig TrajectoryConfig::from_json(const nlohmann::json& j) {
  TrajectoryConfig c;
  try {
    c.joints = j.value("joints", c.joints);
    c.input_dim = j.value("input_dim", c.input_dim);
    c.embed = j.value("embed", c.embed);
    c.context_hidden = j.value("context_hidden", c.context_hidden);
    c.context_layers = j.value("context_layers", c.context_layers);
    c.encoder_hidden = j.value("encoder_hidden", c.encoder_hidden);
    c.latent = j.value("latent", c.latent);
    c.decoder_hidden = j.value("decoder_hidden", c.decoder_hidden);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("trajectory config: ") + e.what());
  }
  if (c.joints != skeleton::kHumanML3DJoints || c.input_dim != kInputDims)
    throw InputError("trajectory config: only 22 joints / 126 input features are supported");
  for (int v : {c.embed, c.context_hidden, c.context_layers, c.encoder_hidden, c.latent, c.decoder_hidden})
    if (v <= 0 || v > 4096) throw InputError("trajectory config: layer sizes must be in 1..4096");
  return c;
}

// ---- network ------------------------------------------------------------------------------------

namespace detail {

torch::Tensor kl_divergence(const Gaussian& q, const Gaussian& p) {
  const auto kl = 0.5 * (p.logvar - q.logvar +
                         (q.logvar.exp() + (q.mu - p.mu).pow(2)) / p.logvar.exp() - 1.0);
  return kl.sum(1).mean();
}

TrajectoryNetImpl::TrajectoryNetImpl(const TrajectoryConfig& c) : cfg(c) {
  namespace tnn = torch::nn;
  in_proj = register_module("in_proj", tnn::Linear(c.input_dim, c.embed));
  ctx_gru = register_module(
      "ctx_gru", tnn::GRU(tnn::GRUOptions(c.embed, c.context_hidden)
                              .num_layers(c.context_layers).batch_first(true).bidirectional(true)));
  const int C = 2 * c.context_hidden;
  enc_gru = register_module(
      "enc_gru", tnn::GRU(tnn::GRUOptions(C + kEgoDims, c.encoder_hidden).batch_first(true).bidirectional(true)));
  enc_out = register_module("enc_out", tnn::Linear(2 * c.encoder_hidden, 2 * c.latent));
  prior1 = register_module("prior1", tnn::Linear(C, c.decoder_hidden));
  prior2 = register_module("prior2", tnn::Linear(c.decoder_hidden, 2 * c.latent));
  dec1 = register_module("dec1", tnn::Linear(C + c.latent, c.decoder_hidden));
  dec2 = register_module("dec2", tnn::Linear(c.decoder_hidden, c.decoder_hidden));
  dec3 = register_module("dec3", tnn::Linear(c.decoder_hidden, kEgoDims));
  in_mean = register_buffer("in_mean", torch::zeros({c.input_dim}));
  in_std = register_buffer("in_std", torch::ones({c.input_dim}));
  out_mean = register_buffer("out_mean", torch::zeros({kEgoDims}));
  out_std = register_buffer("out_std", torch::ones({kEgoDims}));
}

torch::Tensor TrajectoryNetImpl::context(const torch::Tensor& x) {
  const auto h = torch::relu(in_proj->forward(x));
  return std::get<0>(ctx_gru->forward(h));
}

Gaussian TrajectoryNetImpl::encode(const torch::Tensor& ctx, const torch::Tensor& y) {
  const auto out = enc_gru->forward(torch::cat({ctx, y}, 2));
  const auto& hn = std::get<1>(out);  // (2, B, H): forward's last state, backward's first
  const auto h = torch::cat({hn[0], hn[1]}, 1);
  const auto s = enc_out->forward(h);
  return {s.narrow(1, 0, cfg.latent), s.narrow(1, cfg.latent, cfg.latent).clamp(-8, 8)};
}

Gaussian TrajectoryNetImpl::prior(const torch::Tensor& ctx) {
  const auto s = prior2->forward(torch::relu(prior1->forward(ctx.mean(1))));
  return {s.narrow(1, 0, cfg.latent), s.narrow(1, cfg.latent, cfg.latent).clamp(-8, 8)};
}

torch::Tensor TrajectoryNetImpl::decode(const torch::Tensor& ctx, const torch::Tensor& z) {
  const auto zt = z.unsqueeze(1).expand({z.size(0), ctx.size(1), z.size(1)});
  auto h = torch::relu(dec1->forward(torch::cat({ctx, zt}, 2)));
  h = torch::relu(dec2->forward(h));
  return dec3->forward(h);
}

CvaeOutput TrajectoryNetImpl::forward(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& eps) {
  const auto ctx = context(x);
  CvaeOutput o;
  o.q = encode(ctx, y);
  o.p = prior(ctx);
  const auto z = o.q.mu + (eps.defined() ? eps : torch::randn_like(o.q.mu)) * (0.5 * o.q.logvar).exp();
  o.y = decode(ctx, z);
  return o;
}

torch::Tensor TrajectoryNetImpl::infer(const torch::Tensor& x, bool sample) {
  const auto ctx = context(x);
  const Gaussian p = prior(ctx);
  const auto z = sample ? p.mu + torch::randn_like(p.mu) * (0.5 * p.logvar).exp() : p.mu;
  return decode(ctx, z);
}

}  // namespace detail

// ---- model ----------------------------------------------------------------------------------------

TrajectoryModel::TrajectoryModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TrajectoryModel::TrajectoryModel(TrajectoryModel&&) noexcept = default;
TrajectoryModel& TrajectoryModel::operator=(TrajectoryModel&&) noexcept = default;
TrajectoryModel::~TrajectoryModel() = default;

TrajectoryModel TrajectoryModel::create(const TrajectoryConfig& config, std::uint64_t seed) {
  torch::manual_seed(seed);
  auto impl = std::make_unique<Impl>();
  impl->net = detail::TrajectoryNet(TrajectoryConfig::from_json(config.to_json()));
  impl->net->eval();
  impl->meta = {{"format", "oad2d-trajectory"}, {"version", 1}, {"model", config.to_json()}, {"seed", seed}};
  return TrajectoryModel(std::move(impl));
}

TrajectoryModel TrajectoryModel::load(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir, "no such trajectory model folder");
  const std::string meta_path = (fs::path(dir) / "meta.json").string();
  const std::string model_path = (fs::path(dir) / "model.pt").string();
  if (!fs::exists(meta_path))
    throw InputError(meta_path, "missing: not a trajectory model folder (train one with `oad2d train-trajectory`)");
  if (!fs::exists(model_path)) throw InputError(model_path, "missing: the model folder has no weights");
  auto impl = std::make_unique<Impl>();
  try {
    impl->meta = nlohmann::json::parse(read_file(meta_path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(meta_path, std::string("not valid JSON: ") + e.what());
  }
  if (!impl->meta.is_object() || impl->meta.value("format", "") != "oad2d-trajectory")
    throw InputError(meta_path, "not an oad2d trajectory meta.json (\"format\" is not \"oad2d-trajectory\")");
  if (!impl->meta.contains("model")) throw InputError(meta_path, "no \"model\" config");
  TrajectoryConfig cfg;
  try {
    cfg = TrajectoryConfig::from_json(impl->meta.at("model"));
  } catch (const InputError& e) {
    throw InputError(meta_path, e.what());
  }
  nn::ModelFileInfo expect;
  const nn::ModelFileInfo* expect_ptr = nullptr;
  if (impl->meta.contains("model_file")) {
    try {
      expect.bytes = impl->meta.at("model_file").at("bytes").get<std::uint64_t>();
      expect.crc32 = impl->meta.at("model_file").at("crc32").get<std::uint32_t>();
      expect_ptr = &expect;
    } catch (const nlohmann::json::exception& e) {
      throw InputError(meta_path, std::string("bad \"model_file\": ") + e.what());
    }
  }
  impl->net = detail::TrajectoryNet(cfg);
  nn::load_module_file(model_path, *impl->net, expect_ptr);
  impl->net->eval();
  return TrajectoryModel(std::move(impl));
}

void TrajectoryModel::save(const std::string& dir, const nlohmann::json& extra) const {
  fs::create_directories(dir);
  const std::string model_path = (fs::path(dir) / "model.pt").string();
  const nn::ModelFileInfo info = nn::save_module_file(
      model_path, *impl_->net, {{"format", "oad2d-trajectory"}, {"model", config().to_json()}});
  nlohmann::json meta = impl_->meta;
  meta.update(extra);
  meta["format"] = "oad2d-trajectory";
  meta["version"] = 1;
  meta["model"] = config().to_json();
  meta["parameters"] = parameter_count();
  meta["model_file"] = {{"bytes", info.bytes}, {"crc32", info.crc32}};
  meta["oad2d_version"] = OAD2D_VERSION;
  write_file_atomic((fs::path(dir) / "meta.json").string(), meta.dump(2) + "\n");
  impl_->meta = meta;
}

const TrajectoryConfig& TrajectoryModel::config() const { return impl_->net->cfg; }
const nlohmann::json& TrajectoryModel::meta() const { return impl_->meta; }

std::int64_t TrajectoryModel::parameter_count() const {
  std::int64_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += p.numel();
  return n;
}

namespace {

void validate_input(const RootRelativeMotion& in) {
  const Motion& m = in.motion;
  if (m.num_joints != skeleton::kHumanML3DJoints)
    throw InputError("trajectory: expected 22 HumanML3D joints, got " + std::to_string(m.num_joints));
  if (m.frames() < 2) throw InputError("trajectory: need at least 2 frames, got " + std::to_string(m.frames()));
  if (static_cast<std::int64_t>(m.positions.size()) != m.frames() * 66)
    throw InputError("trajectory: positions are not a whole number of frames");
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    if (!std::isfinite(m.positions[i]))
      throw InputError("trajectory: non-finite joint value at frame " + std::to_string(i / 66));
  if (!in.frame_confidence.empty() && static_cast<std::int64_t>(in.frame_confidence.size()) != m.frames())
    throw InputError("trajectory: frame_confidence has " + std::to_string(in.frame_confidence.size()) +
                     " values for " + std::to_string(m.frames()) + " frames");
}

// Moves the whole motion so its lowest joint touches y = 0 and frame 0's root is above the
// origin; the trajectory follows.
void floor_and_origin(Motion& m, GlobalTrajectory& g) {
  float low = std::numeric_limits<float>::infinity();
  for (std::int64_t i = 1; i < static_cast<std::int64_t>(m.positions.size()); i += 3)
    low = std::min(low, m.positions[i]);
  const double ox = g.root.empty() ? 0 : g.root[0][0], oz = g.root.empty() ? 0 : g.root[0][2];
  for (std::size_t i = 0; i + 2 < m.positions.size(); i += 3) {
    m.positions[i] -= static_cast<float>(ox);
    m.positions[i + 1] -= low;
    m.positions[i + 2] -= static_cast<float>(oz);
  }
  for (auto& r : g.root) {
    r[0] -= ox;
    r[1] -= low;
    r[2] -= oz;
  }
}

}  // namespace

EgoTrajectory TrajectoryModel::predict_ego(const RootRelativeMotion& in, const PredictOptions& o) const {
  validate_input(in);
  const std::int64_t T = in.motion.frames();
  const std::vector<double> heading = joint_headings(in.motion);
  std::vector<float> feats = pose_features(in.motion, heading);
  torch::NoGradGuard ng;
  auto& net = *impl_->net;
  auto x = torch::from_blob(feats.data(), {1, T, kInputDims}, torch::kFloat32).clone();
  x = (x - net.in_mean) / net.in_std;
  torch::Tensor y;
  if (o.sample) {
    // A private generator state: sampling must not disturb the caller's torch RNG stream.
    const auto saved = nn::torch_rng_state();
    torch::manual_seed(o.seed);
    y = net.infer(x, true);
    nn::set_torch_rng_state(saved);
  } else {
    y = net.infer(x, false);
  }
  y = (y * net.out_std + net.out_mean).contiguous();
  std::vector<float> a(y.data_ptr<float>(), y.data_ptr<float>() + T * kEgoDims);
  EgoTrajectory e = EgoTrajectory::from_array(a);
  // Frame 0: no step; its Δheading is the observed absolute heading (the network is trained
  // to output 0 there, the body motion does not tell which way the camera sees it).
  e.frames[0].dx = e.frames[0].dz = 0;
  e.frames[0].cos_dh = std::cos(heading[0]);
  e.frames[0].sin_dh = std::sin(heading[0]);
  return e;
}

GlobalMotion TrajectoryModel::predict(const RootRelativeMotion& in, const ImageCues* cues,
                                      const PredictOptions& o) const {
  GlobalMotion out;
  out.ego = predict_ego(in, o);
  const std::int64_t T = in.motion.frames();
  const std::vector<double> observed = joint_headings(in.motion);
  EgoTrajectory e = out.ego;
  // Image cues live in the camera's frame, which is the input's frame: the heading is then the
  // observed one whatever `o.heading` says.
  if (o.heading == HeadingSource::Observed || cues != nullptr) {
    for (std::int64_t t = 1; t < T; ++t) {
      const double d = observed[t] - observed[t - 1];
      e.frames[t].cos_dh = std::cos(d);
      e.frames[t].sin_dh = std::sin(d);
    }
  }
  GlobalTrajectory g = ego_to_global(e);
  const Motion local = local_pose(in.motion, observed);
  if (cues != nullptr) {
    std::int64_t used = 0;
    g.root = fuse_cues(g.root, in.motion, *cues, o, &used);
    out.used_cues = used > 0;
    out.cue_frames = used;
  }
  out.motion = compose_global(local, g);
  out.motion.fps = in.motion.fps > 0 ? in.motion.fps : motion::kMotionFps;
  out.motion.joint_set = "humanml3d22";
  out.motion.confidence = in.motion.confidence;
  floor_and_origin(out.motion, g);
  out.trajectory = std::move(g);
  return out;
}

RootRelativeMotion root_relative(const Motion& global) {
  if (global.num_joints != skeleton::kHumanML3DJoints) throw InputError("root_relative: expected 22 joints");
  RootRelativeMotion r;
  r.motion = global;
  r.motion.joint_set = "humanml3d22";
  for (std::int64_t t = 0; t < global.frames(); ++t) {
    const float* root = global.joint(t, 0);
    const float rx = root[0], ry = root[1], rz = root[2];
    for (int j = 0; j < skeleton::kHumanML3DJoints; ++j) {
      float* p = r.motion.joint(t, j);
      p[0] -= rx;
      p[1] -= ry;
      p[2] -= rz;
    }
  }
  return r;
}

}  // namespace oad2d::trajectory
