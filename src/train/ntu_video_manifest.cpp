// NTU RGB+D video folder → eval-videos manifest (ntu_video_manifest.hpp).
#include "oad2d/train/ntu_video_manifest.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <vector>

#include "oad2d/core/error.hpp"
#include "oad2d/detect/classes.hpp"

namespace oad2d::train {
namespace {

namespace fs = std::filesystem;
using datasets::NtuDataset;
using datasets::NtuProtocol;

bool is_video(const fs::path& p) {
  static const std::vector<std::string> kExt = {".avi", ".mp4", ".mkv", ".mov"};
  return std::find(kExt.begin(), kExt.end(), p.extension().string()) != kExt.end();
}

// "S001C002P003R002A043_rgb.avi" → the name without "_rgb" and the extension.
std::optional<datasets::NtuFileName> ntu_video_name(const fs::path& p) {
  std::string stem = p.stem().string();
  if (stem.size() > 4 && stem.compare(stem.size() - 4, 4, "_rgb") == 0) stem.resize(stem.size() - 4);
  return datasets::parse_ntu_name(stem);
}

std::string split_tag(const datasets::NtuFileName& n, NtuDataset d, NtuProtocol p) {
  try {
    return datasets::to_string(datasets::ntu_split(n, d, p));
  } catch (const UsageError&) {
    return "";  // the protocol is not defined for this release (cross-view on NTU-120, ...)
  }
}

std::string subset_tag(int action, const std::string& cls) {
  if (datasets::ntu_subset_label(datasets::NtuSubset::MCHalf, action) >= 0) return "mc-half";
  if (datasets::ntu_subset_label(datasets::NtuSubset::MC, action) >= 0) return "mc";
  return detect::is_condition(cls) ? "mc" : "normal";
}

}  // namespace

NtuVideoManifest ntu_video_manifest(const std::string& folder, NtuDataset dataset, NtuProtocol protocol) {
  if ((protocol == NtuProtocol::CrossView && dataset != NtuDataset::NTU60) ||
      (protocol == NtuProtocol::CrossSetup && dataset != NtuDataset::NTU120))
    throw UsageError(std::string("ntu-video-manifest: the ") + datasets::to_string(protocol) + " protocol is not defined for " +
                     datasets::to_string(dataset) + " (cross-view: NTU-60, cross-setup: NTU-120)");
  if (!fs::is_directory(folder)) throw InputError(folder, "not a folder (NTU RGB+D videos expected)");
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(folder))
    if (e.is_regular_file() && is_video(e.path())) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  NtuVideoManifest m;
  std::ostringstream tsv;
  tsv << "id\tpath\tlabel\tsplit\txsub\txview\txset\tsetup\tcamera\tperformer\taction\tclass\tsubset\n";
  for (const auto& f : files) {
    const auto n = ntu_video_name(f);
    if (!n || !datasets::ntu_in_dataset(*n, dataset)) {
      ++m.skipped_names;
      continue;
    }
    const std::string cls = detect::class_for_ntu_action(n->action);
    if (cls.empty()) {
      ++m.skipped_actions;
      continue;
    }
    const std::string label = cls == "falling_down" ? "fall" : detect::is_condition(cls) ? cls : "normal";
    auto tag = [&](NtuProtocol p) { return split_tag(*n, dataset, p); };
    char ids[64];
    std::snprintf(ids, sizeof ids, "S%03d\tC%03d\tP%03d\tA%03d", n->setup, n->camera, n->performer, n->action);
    tsv << n->str() << '\t' << fs::relative(f, folder).string() << '\t' << label << '\t' << tag(protocol) << '\t'
        << tag(NtuProtocol::CrossSubject) << '\t' << tag(NtuProtocol::CrossView) << '\t' << tag(NtuProtocol::CrossSetup)
        << '\t' << ids << '\t' << cls << '\t' << subset_tag(n->action, cls) << '\n';
    ++m.rows;
  }
  if (m.rows == 0)
    throw InputError(folder, "no NTU RGB+D video of a known action (S###C###P###R###A###_rgb.avi)");
  m.tsv = tsv.str();
  return m;
}

}  // namespace oad2d::train
