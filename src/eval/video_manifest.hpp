#pragma once
// A real-video benchmark's manifest (docs/benchmark.md): one clip per row of a TSV file with a
// header line. Torch-free; read by `oad2d eval-videos` (video_benchmark.hpp).
//
//   path              the video, relative to the clips folder (default: the manifest's folder)
//   label             normal | fall | <condition> (anything but normal is a positive); empty,
//                     or no label column at all: unlabelled footage, analysed and listed with
//                     its verdict but left out of every score (a plain analysis of many files)
//   event_start_s     optional: when the event starts and ends, in seconds of video time;
//   event_end_s       both or neither, 0 ≤ start ≤ end
//   id                optional: the clip's name in the outputs (default: the path's stem,
//                     suffixed _2, _3 ... where two paths share one)
//   sha256            optional: the bytes the clip must have (checked before it is run)
//   source_repo, source_commit, source_path, licence, notes, bytes, duration_s
//                     provenance, kept in the rows but not grouped on
//   split and every other column: a tag. The table is given per split and per tag value.
//
// Lines that start with '#' and blank lines are skipped. A row that cannot be used (missing
// file, unknown label, bad times, wrong column count, duplicate id) is not fatal: it becomes a
// ManifestProblem naming the line, and the other rows go on. A manifest without a header,
// without a `path` column, or that cannot be read is an InputError.
//
//   auto m = oad2d::eval::read_video_manifest("benchmarks/upfall/manifest.tsv", "/data/upfall");
//   for (const auto& p : m.problems) spdlog::warn("{}:{}: {}", m.path, p.line, p.message);
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace oad2d::eval {

struct VideoClip {
  int line = 0;                       // 1-based line in the manifest
  std::string id;
  std::string path;                   // as resolved (clips folder + manifest path)
  std::string manifest_path;          // as written in the manifest
  std::string label;                  // "normal", "fall", a condition, or "" (unlabelled)
  std::optional<double> event_start_s, event_end_s;
  std::string sha256;                 // lower-case hex, or "" when the manifest gives none
  std::string split;                  // the "split" tag, "" when absent
  std::vector<std::pair<std::string, std::string>> tags;   // every tag column, split included
  std::vector<std::pair<std::string, std::string>> provenance;  // source_*, licence, notes, ...

  bool labelled() const { return !label.empty(); }
  bool positive() const { return labelled() && label != "normal"; }
  bool ordinary() const { return label == "normal"; }
  bool has_event() const { return event_start_s.has_value(); }
};

struct ManifestProblem {
  int line = 0;
  std::string id;        // the row's id or path when it has one
  std::string message;
};

struct VideoManifest {
  std::string path;
  std::vector<std::string> tag_columns;   // in header order
  std::vector<VideoClip> clips;           // the usable rows
  std::vector<ManifestProblem> problems;  // the rows left out, and why
};

// check_files: a row whose video does not exist is a problem (the default); tests of the
// parsing alone may turn it off.
VideoManifest read_video_manifest(const std::string& manifest_path, const std::string& clips_dir = "",
                                  bool check_files = true);

// The columns that are provenance, not tags (see above).
bool is_provenance_column(const std::string& column);

}  // namespace oad2d::eval
