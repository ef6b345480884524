// Camera lists for `watch`: from the command line, or from a JSON / YAML config file.
#include <filesystem>
#include <set>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/pipeline/watch.hpp"

namespace oad2d::pipeline {
namespace {

// yaml-cpp's tree as JSON, so that both formats are read by one function. Every scalar stays a
// string (a camera named "yes" or "no" keeps its name); the fields that are flags read
// true/false/yes/no themselves (flag()).
nlohmann::json yaml_to_json(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      nlohmann::json j = nlohmann::json::object();
      for (const auto& kv : node) j[kv.first.as<std::string>()] = yaml_to_json(kv.second);
      return j;
    }
    case YAML::NodeType::Sequence: {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& item : node) j.push_back(yaml_to_json(item));
      return j;
    }
    case YAML::NodeType::Scalar:
      return node.Scalar();
    default:
      return nullptr;
  }
}

nlohmann::json parse_config(const std::string& path) {
  const std::string text = read_file(path);
  const std::string ext = std::filesystem::path(path).extension().string();
  try {
    if (ext == ".yaml" || ext == ".yml") return yaml_to_json(YAML::Load(text));
    return nlohmann::json::parse(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON: " + e.what());
  }
}

// A JSON boolean, or a YAML one read as text.
bool flag(const nlohmann::json& v, const std::string& where) {
  if (v.is_boolean()) return v.get<bool>();
  if (v.is_string()) {
    const std::string t = v.get<std::string>();
    if (t == "true" || t == "True" || t == "yes" || t == "on") return true;
    if (t == "false" || t == "False" || t == "no" || t == "off") return false;
  }
  throw InputError(where + ": \"realtime\" must be true or false");
}

void check_unique(const std::vector<CameraConfig>& cameras, const std::string& where) {
  std::set<std::string> names;
  for (const auto& c : cameras)
    if (!names.insert(c.name).second) throw InputError(where + ": camera name '" + c.name + "' is used twice");
}

}  // namespace

std::vector<CameraConfig> read_camera_config(const std::string& path) {
  const nlohmann::json j = parse_config(path);
  if (!j.is_object() || !j.contains("cameras") || !j["cameras"].is_array() || j["cameras"].empty())
    throw InputError(path + ": expected {\"cameras\": [{\"name\": ..., \"source\": ...}, ...]}");
  std::vector<CameraConfig> out;
  for (std::size_t i = 0; i < j["cameras"].size(); ++i) {
    const auto& c = j["cameras"][i];
    const std::string where = path + ": cameras[" + std::to_string(i) + "]";
    if (!c.is_object() || !c.contains("source") || !c["source"].is_string() || c["source"].get<std::string>().empty())
      throw InputError(where + ": needs a \"source\" (file, URL or device)");
    CameraConfig cam;
    cam.source = c["source"].get<std::string>();
    cam.name = c.contains("name") && c["name"].is_string() ? c["name"].get<std::string>() : "cam" + std::to_string(i);
    if (cam.name.empty()) throw InputError(where + ": empty \"name\"");
    if (c.contains("realtime")) cam.realtime = flag(c["realtime"], where);
    out.push_back(cam);
  }
  check_unique(out, path);
  return out;
}

std::vector<CameraConfig> cameras_from_sources(const std::vector<std::string>& sources, bool realtime) {
  std::vector<CameraConfig> out;
  for (std::size_t i = 0; i < sources.size(); ++i) out.push_back({"cam" + std::to_string(i), sources[i], realtime});
  return out;
}

}  // namespace oad2d::pipeline
