// Reading a real-video benchmark manifest (video_manifest.hpp).
#include "oad2d/eval/video_manifest.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "oad2d/core/error.hpp"

namespace oad2d::eval {
namespace {

namespace fs = std::filesystem;

const std::set<std::string> kProvenance = {"source_repo", "source_commit", "source_path", "licence",
                                           "license", "notes", "bytes", "duration_s"};
const std::set<std::string> kFields = {"path", "label", "event_start_s", "event_end_s", "id", "sha256"};

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, '\t')) cells.push_back(cell);
  if (!line.empty() && line.back() == '\t') cells.emplace_back();
  for (auto& c : cells) {
    while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
    c.erase(0, c.find_first_not_of(' '));
  }
  return cells;
}

bool is_label(const std::string& s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::islower(static_cast<unsigned char>(c)) || c == '_'; });
}

// "" → nullopt; a number ≥ 0 → it; anything else → throws the message to report.
std::optional<double> parse_seconds(const std::string& s, const std::string& column) {
  if (s.empty()) return std::nullopt;
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || !std::isfinite(v) || v < 0)
    throw InputError(column + " is \"" + s + "\", not a time in seconds ≥ 0");
  return v;
}

bool is_hex_sha256(const std::string& s) {
  return s.size() == 64 && std::all_of(s.begin(), s.end(), [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); });
}

struct Header {
  std::vector<std::string> columns;
  std::map<std::string, std::size_t> index;
  std::string cell(const std::vector<std::string>& row, const std::string& column) const {
    const auto it = index.find(column);
    return it == index.end() || it->second >= row.size() ? std::string() : row[it->second];
  }
};

Header parse_header(const std::string& line, const std::string& manifest) {
  Header h;
  h.columns = split_tabs(line);
  for (std::size_t i = 0; i < h.columns.size(); ++i) {
    if (h.columns[i].empty()) throw InputError(manifest, "header column " + std::to_string(i + 1) + " has no name");
    if (!h.index.emplace(h.columns[i], i).second)
      throw InputError(manifest, "header names column \"" + h.columns[i] + "\" twice");
  }
  for (const char* needed : {"path"})
    if (!h.index.count(needed))
      throw InputError(manifest, std::string("the header has no \"") + needed +
                                     "\" column (a manifest is a TSV file whose first line names its columns)");
  return h;
}

// One row → a clip; throws InputError with the reason when the row cannot be used.
VideoClip parse_row(const Header& h, const std::vector<std::string>& row, int line, const fs::path& clips_dir,
                    bool check_files) {
  if (row.size() != h.columns.size())
    throw InputError(std::to_string(row.size()) + " columns, the header has " + std::to_string(h.columns.size()));
  VideoClip c;
  c.line = line;
  c.manifest_path = h.cell(row, "path");
  if (c.manifest_path.empty()) throw InputError("no path");
  const fs::path p(c.manifest_path);
  c.path = (p.is_absolute() ? p : clips_dir / p).lexically_normal().string();
  c.id = h.cell(row, "id");
  if (c.id.empty()) c.id = p.stem().string();
  c.label = h.index.count("label") ? h.cell(row, "label") : std::string();
  if (c.labelled() && !is_label(c.label))
    throw InputError("label \"" + c.label + "\" is not normal, fall or a condition name");
  c.event_start_s = parse_seconds(h.cell(row, "event_start_s"), "event_start_s");
  c.event_end_s = parse_seconds(h.cell(row, "event_end_s"), "event_end_s");
  if (c.event_start_s.has_value() != c.event_end_s.has_value())
    throw InputError("event_start_s and event_end_s must be given both or neither");
  if (c.event_start_s && *c.event_end_s < *c.event_start_s) throw InputError("the event ends before it starts");
  if (c.event_start_s && !c.positive())
    throw InputError(c.labelled() ? "an ordinary (normal) clip has no event times" : "an unlabelled clip has no event times");
  c.sha256 = h.cell(row, "sha256");
  std::transform(c.sha256.begin(), c.sha256.end(), c.sha256.begin(), [](unsigned char ch) { return std::tolower(ch); });
  if (!c.sha256.empty() && !is_hex_sha256(c.sha256)) throw InputError("sha256 is not 64 hex digits");
  for (std::size_t i = 0; i < h.columns.size(); ++i) {
    const std::string& col = h.columns[i];
    if (kFields.count(col)) continue;
    (is_provenance_column(col) ? c.provenance : c.tags).emplace_back(col, row[i]);
    if (col == "split") c.split = row[i];
  }
  if (check_files && !fs::is_regular_file(c.path)) throw InputError("no such file: " + c.path);
  return c;
}

bool is_id_char(char ch) {
  return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.' || ch == '+';
}

bool is_safe_id(const std::string& id) {
  // The id names the clip's folder under DIR/clips: it must stay one plain folder name.
  if (id.empty() || id[0] == '.' || id.size() > 200) return false;
  for (const char* suffix : {".partial", ".log"})
    if (id.size() >= std::strlen(suffix) && id.compare(id.size() - std::strlen(suffix), std::string::npos, suffix) == 0)
      return false;
  return std::all_of(id.begin(), id.end(), is_id_char);
}

// An id for an unnamed row from its path's stem: unsafe characters become '_'.
std::string id_from_stem(std::string stem) {
  for (char& ch : stem)
    if (!is_id_char(ch)) ch = '_';
  if (stem.empty() || stem[0] == '.') stem.insert(0, "clip");
  return is_safe_id(stem) ? stem : "clip";
}

// Every id handed out is unique: named rows keep theirs (a repeat is a problem), unnamed rows
// get their stem, suffixed _2, _3 ... past every id already taken or named anywhere.
void assign_ids(VideoManifest& m, std::vector<std::pair<VideoClip, bool>>& parsed) {
  std::set<std::string> named, taken;
  for (const auto& [c, is_named] : parsed)
    if (is_named) named.insert(c.id);
  for (auto& [c, is_named] : parsed) {
    if (is_named) {
      if (!taken.insert(c.id).second) {
        m.problems.push_back({c.line, c.id, "id \"" + c.id + "\" is used twice"});
        continue;
      }
    } else {
      const std::string base = c.id;
      for (int k = 2; taken.count(c.id) || named.count(c.id); ++k) c.id = base + "_" + std::to_string(k);
      taken.insert(c.id);
    }
    m.clips.push_back(std::move(c));
  }
  std::sort(m.problems.begin(), m.problems.end(), [](const ManifestProblem& a, const ManifestProblem& b) { return a.line < b.line; });
}

}  // namespace

bool is_provenance_column(const std::string& column) { return kProvenance.count(column) > 0; }

VideoManifest read_video_manifest(const std::string& manifest_path, const std::string& clips_dir, bool check_files) {
  std::ifstream in(manifest_path);
  if (!in) throw InputError(manifest_path, "cannot read the manifest");
  VideoManifest m;
  m.path = manifest_path;
  // Absolute, so that a clip path never reads as an option of the analyze it is given to.
  fs::path root = clips_dir.empty() ? fs::path(manifest_path).parent_path() : fs::path(clips_dir);
  root = fs::absolute(root.empty() ? fs::path(".") : root);
  std::optional<Header> header;
  std::vector<std::pair<VideoClip, bool>> parsed;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (n == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte-order mark
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    if (!header) {
      header = parse_header(line, manifest_path);
      for (const auto& col : header->columns)
        if (!kFields.count(col) && !is_provenance_column(col)) m.tag_columns.push_back(col);
      continue;
    }
    const auto row = split_tabs(line);
    const std::string named_id = header->cell(row, "id");
    try {
      VideoClip c = parse_row(*header, row, n, root, check_files);
      if (!named_id.empty() && !is_safe_id(named_id))
        throw InputError("id \"" + named_id + "\" is not a plain name (letters, digits, . _ - +, not starting with .)");
      if (named_id.empty()) c.id = id_from_stem(c.id);
      parsed.emplace_back(std::move(c), !named_id.empty());
    } catch (const InputError& e) {
      m.problems.push_back({n, named_id.empty() ? header->cell(row, "path") : named_id, e.what()});
    }
  }
  if (!header) throw InputError(manifest_path, "empty manifest: no header line");
  assign_ids(m, parsed);
  return m;
}

}  // namespace oad2d::eval
