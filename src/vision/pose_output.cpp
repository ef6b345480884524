// landmarks.npz / landmarks.json of `oad2d pose` (see pose_output.hpp).
#include "oad2d/vision/pose_output.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/npy.hpp"
#include "oad2d/skeleton/joint_sets.hpp"
#include "oad2d/vision/blazepose_landmarks.hpp"

namespace oad2d::vision {
namespace {

constexpr int J = kPoseLandmarkCount;

double round_to(double v, double step) {
  return std::isfinite(v) ? std::round(v / step) * step : 0.0;  // JSON has no NaN
}

nlohmann::json points_json(const std::vector<cv::Point3f>& pts, double step) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : pts) a.push_back({round_to(p.x, step), round_to(p.y, step), round_to(p.z, step)});
  return a;
}

nlohmann::json values_json(const std::vector<float>& v, double step) {
  nlohmann::json a = nlohmann::json::array();
  for (float x : v) a.push_back(round_to(x, step));
  return a;
}

// Copies a 33-long per-joint vector (padding/truncating defensively) into dst.
template <class T, class U>
void put(T* dst, const std::vector<U>& src) {
  for (int j = 0; j < J; ++j) dst[j] = j < static_cast<int>(src.size()) ? static_cast<T>(src[j]) : T{};
}

void put_points(float* dst, const std::vector<cv::Point3f>& src) {
  for (int j = 0; j < J; ++j) {
    const cv::Point3f p = j < static_cast<int>(src.size()) ? src[j] : cv::Point3f();
    dst[3 * j] = p.x;
    dst[3 * j + 1] = p.y;
    dst[3 * j + 2] = p.z;
  }
}

npz::Members to_npz(const std::vector<PoseRecord>& rs) {
  const auto N = static_cast<std::int64_t>(rs.size());
  Array frame(DType::Int64, {N}), time(DType::Float64, {N}), id(DType::Int32, {N});
  Array observed(DType::Bool, {N}), score(DType::Float32, {N});
  Array image(DType::Float32, {N, J, 3}), world(DType::Float32, {N, J, 3});
  Array vis(DType::Float32, {N, J}), pres(DType::Float32, {N, J}), conf(DType::Float32, {N, J});
  Array inferred(DType::Bool, {N, J});
  for (std::int64_t i = 0; i < N; ++i) {
    const PoseRecord& r = rs[i];
    frame.data<std::int64_t>()[i] = r.frame_index;
    time.data<double>()[i] = r.time_s;
    id.data<std::int32_t>()[i] = r.person_id;
    observed.data<bool>()[i] = r.observed;
    score.data<float>()[i] = r.score;
    put_points(image.data<float>() + i * J * 3, r.image);
    put_points(world.data<float>() + i * J * 3, r.world);
    put(vis.data<float>() + i * J, r.visibility);
    put(pres.data<float>() + i * J, r.presence);
    put(conf.data<float>() + i * J, r.confidence);
    bool* inf = inferred.data<bool>() + i * J;
    for (int j = 0; j < J; ++j) inf[j] = j < static_cast<int>(r.inferred.size()) && r.inferred[j];
  }
  return {{"frame_index", frame}, {"time_s", time},     {"person_id", id},
          {"observed", observed},  {"score", score},     {"image", image},
          {"world", world},        {"visibility", vis},  {"presence", pres},
          {"confidence", conf},    {"inferred", inferred}};
}

nlohmann::json to_json(const std::vector<PoseRecord>& rs, const PoseRunInfo& info) {
  nlohmann::json j;
  j["format"] = "oad2d-pose";
  j["version"] = 1;
  j["video"] = info.video;
  j["width"] = info.width;
  j["height"] = info.height;
  j["fps"] = info.fps;
  j["frames"] = info.frames.size();
  j["model"] = info.model;
  j["flow"] = info.flow;
  std::vector<int> ids;
  for (const auto& r : rs)
    if (std::find(ids.begin(), ids.end(), r.person_id) == ids.end()) ids.push_back(r.person_id);
  std::sort(ids.begin(), ids.end());
  j["person_found"] = !rs.empty();
  j["message"] = rs.empty() ? "no person found" : std::to_string(ids.size()) + " person track(s)";
  j["person_ids"] = ids;
  j["num_records"] = rs.size();
  j["joint_names"] = skeleton::joint_set(skeleton::JointSetId::BlazePose33).names;
  // Records grouped by frame index, every processed frame listed.
  std::map<std::int64_t, std::vector<const PoseRecord*>> by_frame;
  for (const auto& r : rs) by_frame[r.frame_index].push_back(&r);
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& [index, time] : info.frames) {
    nlohmann::json f;
    f["frame_index"] = index;
    f["time_s"] = round_to(time, 1e-6);
    nlohmann::json people = nlohmann::json::array();
    for (const PoseRecord* r : by_frame[index]) {
      nlohmann::json p;
      p["id"] = r->person_id;
      p["observed"] = r->observed;
      p["score"] = round_to(r->score, 1e-4);
      p["image"] = points_json(r->image, 0.01);
      p["world"] = points_json(r->world, 1e-4);
      p["visibility"] = values_json(r->visibility, 1e-4);
      p["presence"] = values_json(r->presence, 1e-4);
      p["confidence"] = values_json(r->confidence, 1e-4);
      nlohmann::json inf = nlohmann::json::array();
      for (auto v : r->inferred) inf.push_back(v ? 1 : 0);
      p["inferred"] = inf;
      people.push_back(std::move(p));
    }
    f["people"] = std::move(people);
    frames.push_back(std::move(f));
  }
  j["frames_data"] = std::move(frames);
  return j;
}

}  // namespace

void write_pose_outputs(const std::string& dir, const std::vector<PoseRecord>& records,
                        const PoseRunInfo& info) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the output folder: " + ec.message());
  npz::save(dir + "/landmarks.npz", to_npz(records), /*compress=*/true);
  write_file_atomic(dir + "/landmarks.json", to_json(records, info).dump(1) + "\n");
}

std::vector<PoseRecord> load_pose_records(const std::string& path) {
  const npz::Members m = npz::load(path);
  const Array& frame = npz::get(m, "frame_index", path);
  const auto N = frame.size();
  auto check = [&](const std::string& key, std::vector<std::int64_t> shape) -> const Array& {
    const Array& a = npz::get(m, key, path);
    if (a.shape() != shape)
      throw InputError(path, key + " has shape " + a.shape_string() + ", expected " +
                                 Array(DType::Float32, shape).shape_string());
    return a;
  };
  if (frame.ndim() != 1) throw InputError(path, "frame_index must be 1-d");
  const auto fi = frame.to_vector<std::int64_t>();
  const auto ts = check("time_s", {N}).to_vector<double>();
  const auto id = check("person_id", {N}).to_vector<std::int64_t>();
  const auto img = check("image", {N, J, 3}).to_vector<float>();
  const auto wld = check("world", {N, J, 3}).to_vector<float>();
  const auto vis = check("visibility", {N, J}).to_vector<float>();
  const auto inf = check("inferred", {N, J}).to_vector<std::int64_t>();
  auto optional = [&](const std::string& key, std::vector<std::int64_t> shape) {
    for (const auto& [k, a] : m)
      if (k == key && a.shape() == shape) return a.to_vector<float>();
    return std::vector<float>();
  };
  const auto obs = optional("observed", {N}), score = optional("score", {N});
  const auto pres = optional("presence", {N, J}), conf = optional("confidence", {N, J});
  std::vector<PoseRecord> out(N);
  for (std::int64_t i = 0; i < N; ++i) {
    PoseRecord& r = out[i];
    r.frame_index = fi[i];
    r.time_s = ts[i];
    r.person_id = static_cast<int>(id[i]);
    r.observed = obs.empty() || obs[i] != 0;
    r.score = score.empty() ? 0.f : score[i];
    for (int j = 0; j < J; ++j) {
      const std::size_t k = (i * J + j) * 3;
      r.image.emplace_back(img[k], img[k + 1], img[k + 2]);
      r.world.emplace_back(wld[k], wld[k + 1], wld[k + 2]);
      r.visibility.push_back(vis[i * J + j]);
      r.presence.push_back(pres.empty() ? 0.f : pres[i * J + j]);
      r.confidence.push_back(conf.empty() ? vis[i * J + j] : conf[i * J + j]);
      r.inferred.push_back(inf[i * J + j] != 0);
    }
  }
  return out;
}

}  // namespace oad2d::vision
