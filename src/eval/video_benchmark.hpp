#pragma once
// `oad2d eval-videos`: runs `oad2d analyze` on every clip of a manifest (video_manifest.hpp)
// and scores the results (video_scoring.hpp). Torch-free: each clip is analysed by a child
// process of the oad2d program, so that one clip that fails (or crashes) costs that clip only,
// the children run side by side (`jobs`), and each child's memory is returned when it ends.
//
// Output folder:
//   DIR/clips/<id>/result.json    what analyze wrote (+ motion_<id>.npz, report.html, analyze.log)
//   DIR/clips/<id>/eval_key.json  what the result was made from (below)
//   DIR/results.json              {"format": "oad2d-eval-videos", "options", "groups": [...],
//                                  "clips": [...], "paper_tables": {...}, "problems": [...]}
//   DIR/results.md                the same as Markdown tables
//   (results-<split>[+<split>].json / .md for a run of some splits only)
// A clip is analysed into DIR/clips/<id>.partial.<pid> and renamed when analyze has succeeded, so an
// interrupted run leaves no half result; running again resumes: a clip whose eval_key.json
// matches is not analysed again. The key is the SHA-256 of the clip's bytes, the oad2d
// program's bytes, every file of the model folders it loads, and the analyze options.
//
// A clip whose file does not match the manifest's sha256, or that analyze cannot read (exit 3)
// or crashes on (or that runs past clip_timeout_s), is reported as failed and the others go on.
// A manifest without a usable row is an InputError. An analyze option that analyze
// rejects (exit 2) stops the run: every clip would fail the same way.
// A SIGINT or SIGTERM of eval-videos stops the children too, then ends eval-videos by that
// signal; the next run resumes (a stale partial folder is removed).
// With `rescore`, nothing is analysed: the results already in DIR are scored again (after a
// change to the scoring or the manifest's event times), whatever program made them.
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "oad2d/eval/video_manifest.hpp"
#include "oad2d/eval/video_scoring.hpp"

namespace oad2d::eval {

// Several eval-videos processes (ranks) sharing one manifest (docs/distributed.md). Every rank
// claims clips one at a time from a shared counter, longest file first, so that a long clip
// starts early and no rank sits idle while another works through a queue of its own. A rank
// posts what each of its clips gave (result.json or the failure); rank 0 gathers them into
// the one table. A clip claimed by a rank that stops (its heartbeat ceases) is analysed by
// rank 0; the table takes the first result posted for each clip, so nothing counts twice.
// Implemented over c10d's TCPStore by the CLI (nn/distributed.hpp); eval stays torch-free.
class SharedClipQueue {
 public:
  virtual ~SharedClipQueue() = default;
  virtual int rank() const = 0;
  virtual int world() const = 0;
  // The next unclaimed position in [0, n) (the same claim order on every rank), marked as
  // this rank's; nullopt when every clip is claimed.
  virtual std::optional<std::size_t> claim(std::size_t n) = 0;
  virtual void post(std::size_t position, const std::string& outcome) = 0;
  virtual std::optional<std::string> posted(std::size_t position) = 0;
  // The rank that claimed `position` has stopped: no heartbeat for the queue's timeout.
  virtual bool claimer_lost(std::size_t position) = 0;
};

struct VideoBenchmarkOptions {
  std::string manifest, clips_dir, out_dir;
  std::string program;                      // the oad2d executable ("" = this process's)
  std::vector<std::string> analyze_args;    // passed to every `oad2d analyze` after the clip
  int jobs = 1;
  int threads_per_job = 1;                  // each child's --threads
  bool reports = false;                     // keep report.html (analyze --no-report otherwise)
  bool progress = false;
  double clip_timeout_s = 0;                // > 0: an analyze running longer is stopped (clip failed)
  bool rescore = false;                     // score the results already in DIR, whatever made them
                                            // (no analysis; a clip without one is failed)
  std::vector<std::string> only_splits;     // run only these splits ("" = every clip)
  std::vector<std::string> mc_half;         // the MC-Half conditions of Table 2 / 4 (detect::mc_half_names())
  SharedClipQueue* queue = nullptr;         // several ranks: share the clips (above); rank 0 writes the table
};

struct VideoBenchmarkResult {
  VideoManifest manifest;
  std::vector<ClipOutcome> outcomes;
  std::vector<GroupScores> groups;
  int analysed = 0, resumed = 0;
  nlohmann::ordered_json json;
};

VideoBenchmarkResult run_video_benchmark(const VideoBenchmarkOptions& options);
// The name of the result files without extension: "results", or "results-<split>[+<split>...]".
std::string results_stem(const VideoBenchmarkOptions& options);

// Lower-case hex SHA-256 of a file's bytes / of a string. Throws InputError naming the file.
std::string sha256_file(const std::string& path);
std::string sha256_string(const std::string& bytes);
// SHA-256 over the relative path, size and bytes of every regular file under each folder
// (sorted, so that it does not depend on directory order); a missing folder counts as empty.
std::string sha256_folders(const std::vector<std::string>& folders);

}  // namespace oad2d::eval
