#include "oad2d/trajectory/trajectory_data.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "oad2d/core/error.hpp"
#include "oad2d/core/npy.hpp"

namespace fs = std::filesystem;

namespace oad2d::trajectory {

std::vector<float> pose_features(const Motion& rr, const std::vector<double>& heading) {
  const Motion local = local_pose(rr, heading);
  const std::int64_t T = local.frames();
  std::vector<float> f(static_cast<std::size_t>(T) * kInputDims, 0.0f);
  for (std::int64_t t = 0; t < T; ++t) {
    float* row = f.data() + t * kInputDims;
    for (int j = 1; j < 22; ++j)
      for (int k = 0; k < 3; ++k) {
        const float v = local.joint(t, j)[k];
        row[(j - 1) * 3 + k] = v;
        row[63 + (j - 1) * 3 + k] = t > 0 ? v - local.joint(t - 1, j)[k] : 0.0f;
      }
  }
  return f;
}

std::vector<float> ego_targets(const Motion& global) {
  EgoTrajectory e = global_to_ego(trajectory_from_joints(global));
  if (!e.frames.empty()) {
    e.frames[0].cos_dh = 1;
    e.frames[0].sin_dh = 0;
  }
  return e.to_array();
}

std::vector<std::string> read_split_ids(const std::string& root, const std::string& split) {
  const std::string path = (fs::path(root) / (split + ".txt")).string();
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the split file");
  std::vector<std::string> ids;
  for (std::string line; std::getline(in, line);) {
    const auto b = line.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) continue;
    const auto e = line.find_last_not_of(" \t\r\n");
    ids.push_back(line.substr(b, e - b + 1));
  }
  if (ids.empty()) throw InputError(path + ": no clip ids");
  return ids;
}

std::map<std::string, std::string> read_clip_classes(const std::string& root) {
  std::map<std::string, std::string> out;
  const std::string path = (fs::path(root) / "labels.jsonl").string();
  std::ifstream in(path);
  if (!in) return out;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.find_first_not_of(" \t\r\n") == std::string::npos) continue;
    try {
      const auto j = nlohmann::json::parse(line);
      out[j.at("id").get<std::string>()] = j.value("class", std::string());
    } catch (const std::exception& e) {
      throw InputError(path + ":" + std::to_string(line_no) + ": " + e.what());
    }
  }
  return out;
}

TrajectoryClip load_trajectory_clip(const std::string& root, const std::string& id,
                                    const std::string& cls) {
  const std::string path = (fs::path(root) / "new_joints" / (id + ".npy")).string();
  const Array a = npy::load(path);
  if (a.ndim() != 3 || a.dim(1) != 22 || a.dim(2) != 3 || a.dim(0) < 2)
    throw InputError(path + ": expected (T>=2, 22, 3) joints, got " + a.shape_string());
  TrajectoryClip c;
  c.id = id;
  c.cls = cls;
  c.global.fps = 20;
  c.global.joint_set = "humanml3d22";
  c.global.num_joints = 22;
  c.global.positions = a.to_vector<float>();
  for (std::size_t i = 0; i < c.global.positions.size(); ++i)
    if (!std::isfinite(c.global.positions[i]))
      throw InputError(path + ": non-finite value at frame " + std::to_string(i / 66));
  c.heading = joint_headings(c.global);
  c.features = pose_features(c.global, c.heading);
  c.targets = ego_targets(c.global);
  return c;
}

}  // namespace oad2d::trajectory
