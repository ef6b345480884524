// The real-video benchmark's manifest, per-clip scoring and table (eval/video_*.hpp), on
// manifests and result.json documents made here; the end-to-end run with real analyze child
// processes is tests/pipeline/test_eval_videos_cli.cpp.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "oad2d/core/error.hpp"
#include "oad2d/eval/video_benchmark.hpp"
#include "oad2d/eval/video_manifest.hpp"
#include "oad2d/eval/video_scoring.hpp"
#include "support/test_support.hpp"

namespace {

using oad2d::eval::ClipOutcome;
using oad2d::eval::ClipStatus;
using oad2d::eval::VideoClip;
using oad2d::test::TempDir;
using oad2d::test::write_text;
using Json = nlohmann::json;

TEST(VideoManifest, ReadsRowsTagsAndProvenanceAndReportsBadRowsWithTheirLine) {
  TempDir dir;
  write_text(dir.file("a.mp4"), "x");
  write_text(dir.file("b.mp4"), "y");
  write_text(dir.file("m.tsv"),
             "# a comment\n"
             "path\tlabel\tevent_start_s\tevent_end_s\tsplit\tcamera\tsource_repo\n"
             "a.mp4\tfall\t1.5\t2.5\ttest\t1\towner/repo\n"
             "\n"
             "b.mp4\tnormal\t\t\ttune\t2\towner/repo\n"
             "missing.mp4\tnormal\t\t\ttune\t2\t-\n"
             "a.mp4\tfall\t3\t1\ttest\t1\t-\n"
             "a.mp4\tfall\t3\t\ttest\t1\t-\n"
             "a.mp4\tFall!\t\t\ttest\t1\t-\n"
             "b.mp4\tnormal\t1\t2\ttest\t1\t-\n"
             "a.mp4\tfall\tsoon\t2\ttest\t1\t-\n"
             "a.mp4\tfall\n"
             "b.mp4\tnormal\t\t\ttest\t3\t-\n");
  const auto m = oad2d::eval::read_video_manifest(dir.file("m.tsv"));
  ASSERT_EQ(m.clips.size(), 3u);
  EXPECT_EQ(m.tag_columns, (std::vector<std::string>{"split", "camera"}));
  const VideoClip& a = m.clips[0];
  EXPECT_EQ(a.id, "a");
  EXPECT_EQ(a.line, 3);
  EXPECT_EQ(a.path, dir.file("a.mp4"));
  EXPECT_TRUE(a.positive());
  EXPECT_DOUBLE_EQ(*a.event_start_s, 1.5);
  EXPECT_DOUBLE_EQ(*a.event_end_s, 2.5);
  EXPECT_EQ(a.split, "test");
  EXPECT_EQ(a.provenance.front().first, "source_repo");
  EXPECT_FALSE(m.clips[1].positive());
  EXPECT_EQ(m.clips[2].id, "b_2") << "a second unnamed row of one path gets its own id";
  ASSERT_EQ(m.problems.size(), 7u);
  EXPECT_EQ(m.problems[0].line, 6);
  EXPECT_NE(m.problems[0].message.find("no such file"), std::string::npos);
  EXPECT_NE(m.problems[1].message.find("ends before it starts"), std::string::npos);
  EXPECT_NE(m.problems[2].message.find("both or neither"), std::string::npos);
  EXPECT_NE(m.problems[3].message.find("label"), std::string::npos);
  EXPECT_NE(m.problems[4].message.find("no event times"), std::string::npos);
  EXPECT_NE(m.problems[5].message.find("soon"), std::string::npos);
  EXPECT_NE(m.problems[6].message.find("columns"), std::string::npos);
}

TEST(VideoManifest, RowsWithoutALabelAreUnlabelledFootage) {
  TempDir dir;
  write_text(dir.file("a.mp4"), "x");
  write_text(dir.file("plain.tsv"), "path\tcamera\na.mp4\thall\n");
  const auto plain = oad2d::eval::read_video_manifest(dir.file("plain.tsv"));
  ASSERT_EQ(plain.clips.size(), 1u);
  EXPECT_FALSE(plain.clips[0].labelled());
  EXPECT_FALSE(plain.clips[0].positive());
  EXPECT_FALSE(plain.clips[0].ordinary());
  write_text(dir.file("mixed.tsv"), "path\tlabel\tevent_start_s\tevent_end_s\na.mp4\t\t\t\na.mp4\t\t1\t2\n");
  const auto mixed = oad2d::eval::read_video_manifest(dir.file("mixed.tsv"));
  ASSERT_EQ(mixed.clips.size(), 1u);
  EXPECT_FALSE(mixed.clips[0].labelled());
  ASSERT_EQ(mixed.problems.size(), 1u);
  EXPECT_NE(mixed.problems[0].message.find("an unlabelled clip has no event times"), std::string::npos);
}

TEST(VideoManifest, AManifestWithoutAPathColumnIsAnInputError) {
  TempDir dir;
  write_text(dir.file("m.tsv"), "file\tlabel\na.mp4\tfall\n");
  EXPECT_THROW(oad2d::eval::read_video_manifest(dir.file("m.tsv")), oad2d::InputError);
  write_text(dir.file("empty.tsv"), "# nothing\n");
  EXPECT_THROW(oad2d::eval::read_video_manifest(dir.file("empty.tsv")), oad2d::InputError);
  EXPECT_THROW(oad2d::eval::read_video_manifest(dir.file("none.tsv")), oad2d::InputError);
}

Json window(double start, double end, bool abnormal) {
  return {{"start_s", start}, {"end_s", end}, {"label", abnormal ? "abnormal" : "normal"}};
}

Json result_with(const Json& verdict, const std::vector<Json>& people, double duration) {
  return {{"video", {{"duration_s", duration}}}, {"verdict", verdict}, {"people", people}, {"message", "nobody judged"}};
}

VideoClip clip(const std::string& label, std::optional<double> start = {}, std::optional<double> end = {}) {
  VideoClip c;
  c.id = "c";
  c.label = label;
  c.event_start_s = start;
  c.event_end_s = end;
  return c;
}

TEST(VideoScoring, AFoundFallGetsItsLatencyFromTheFirstWindowAfterTheStartAndItsSpanFromTheEventSpan) {
  // As result.json has it: the event span is in the person's verdict, the scene's names the person.
  const Json person_verdict = {{"label", "abnormal"}, {"condition", "falling_down"}, {"start_s", 2.0},
                               {"end_s", 8.0},        {"event_start_s", 3.2},          {"event_end_s", 4.1}};
  const Json other = {{"id", 0}, {"status", "judged"}, {"windows", {window(0, 4, false)}},
                      {"verdict", {{"label", "normal"}, {"event_start_s", 0.0}, {"event_end_s", 0.5}}}};
  const Json person = {{"id", 1},
                       {"status", "judged"},
                       {"windows", {window(0, 4, false), window(2, 6, true), window(4, 8, true)}},
                       {"verdict", person_verdict}};
  const Json verdict = {{"label", "abnormal"}, {"condition", "falling_down"}, {"person_id", 1}, {"start_s", 2.0},
                        {"end_s", 8.0}};
  const ClipOutcome o = oad2d::eval::score_clip(clip("fall", 3.0, 4.0), result_with(verdict, {other, person}, 9));
  EXPECT_EQ(o.status, ClipStatus::Judged);
  EXPECT_TRUE(o.flagged);
  EXPECT_TRUE(o.as_fall);
  EXPECT_TRUE(o.correct());
  EXPECT_DOUBLE_EQ(*o.latency_s, 3.0);        // window 2–6 s ends 3 s after the event's start
  EXPECT_NEAR(*o.span_offset_s, 0.2, 1e-12);  // max(|3.2 − 3|, |4.1 − 4|)
  // Without an event span the windows' span counts.
  Json no_event = person;
  no_event["verdict"].erase("event_start_s");
  no_event["verdict"].erase("event_end_s");
  const ClipOutcome w = oad2d::eval::score_clip(clip("fall", 3.0, 4.0), result_with(verdict, {other, no_event}, 9));
  EXPECT_DOUBLE_EQ(*w.span_offset_s, 4.0);    // max(|2 − 3|, |8 − 4|)
}

TEST(VideoScoring, AnOrdinaryClipCountsMergedAlarmsAndNobodyJudgedIsNotNormal) {
  const Json a = {{"status", "judged"}, {"windows", {window(0, 4, true), window(2, 6, true), window(10, 14, true)}}};
  const Json b = {{"status", "judged"}, {"windows", {window(5, 9, true), window(20, 24, false)}}};
  const Json verdict = {{"label", "abnormal"}, {"condition", "headache"}, {"start_s", 0.0}, {"end_s", 6.0}};
  const ClipOutcome o = oad2d::eval::score_clip(clip("normal"), result_with(verdict, {a, b}, 30));
  EXPECT_EQ(o.false_alarms, 2);   // 0–9 s (three overlapping windows of two people) and 10–14 s
  EXPECT_FALSE(o.correct());
  const Json unjudged = {{"status", "not_judged"}, {"windows", Json::array()}};
  const ClipOutcome n = oad2d::eval::score_clip(clip("normal"), result_with({{"label", "unknown"}}, {unjudged}, 30));
  EXPECT_EQ(n.status, ClipStatus::NotJudged);
  EXPECT_FALSE(n.correct());
  EXPECT_EQ(n.reason, "nobody judged");
}

TEST(VideoScoring, UnlabelledClipsAreListedWithTheirVerdictAndLeftOutOfEveryScore) {
  const Json person = {{"status", "judged"}, {"windows", {window(3, 7, true)}}};
  const Json verdict = {{"label", "abnormal"}, {"condition", "falling_down"}, {"start_s", 3.0}, {"end_s", 7.0}};
  std::vector<ClipOutcome> outcomes = {oad2d::eval::score_clip(clip(""), result_with(verdict, {person}, 60)),
                                       oad2d::eval::score_clip(clip("normal"), result_with({{"label", "normal"}}, {{{"status", "judged"}}}, 60))};
  const ClipOutcome& u = outcomes[0];
  EXPECT_TRUE(u.flagged);
  EXPECT_EQ(u.false_alarms, 0);
  ASSERT_TRUE(u.flagged_start_s.has_value());
  EXPECT_DOUBLE_EQ(*u.flagged_start_s, 3.0);
  EXPECT_DOUBLE_EQ(*u.flagged_end_s, 7.0);
  EXPECT_FALSE(u.correct());
  const auto table = oad2d::eval::score_table(outcomes, {});
  EXPECT_EQ(table[0].clips, 2);
  EXPECT_EQ(table[0].unlabelled, 1);
  EXPECT_EQ(table[0].positives, 0);
  EXPECT_EQ(table[0].ordinary, 1);
  EXPECT_DOUBLE_EQ(table[0].specificity, 1.0);
  EXPECT_EQ(table[0].false_positive_clips, 0);
  const auto j = oad2d::eval::outcome_json(u);
  EXPECT_TRUE(j["label"].is_null());
  EXPECT_TRUE(j["correct"].is_null());
  const std::string md = oad2d::eval::benchmark_markdown(table, outcomes, {}, "t");
  EXPECT_NE(md.find("## Unlabelled clips"), std::string::npos) << md;
  EXPECT_NE(md.find("| c | judged | abnormal (falling_down) | 3.0–7.0 |"), std::string::npos) << md;
  EXPECT_TRUE(oad2d::eval::paper_tables(outcomes, {}).empty()) << "no labelled positive: no paper table";
}

TEST(VideoScoring, GroupsAddUpPerSplitAndPerTagValue) {
  std::vector<ClipOutcome> outcomes;
  auto add = [&](const std::string& label, const std::string& split, const std::string& camera, bool flagged,
                 double duration, int alarms) {
    ClipOutcome o;
    o.clip = clip(label);
    o.clip.split = split;
    o.clip.tags = {{"split", split}, {"camera", camera}};
    o.status = ClipStatus::Judged;
    o.flagged = flagged;
    o.duration_s = duration;
    o.false_alarms = alarms;
    outcomes.push_back(o);
  };
  add("fall", "test", "1", true, 10, 0);
  add("fall", "test", "2", false, 10, 0);
  add("normal", "test", "1", false, 1800, 0);
  add("normal", "test", "2", true, 1800, 3);
  add("fall", "tune", "1", true, 10, 0);
  const auto table = oad2d::eval::score_table(outcomes, {"split", "camera"});
  std::vector<std::string> names;
  for (const auto& g : table) names.push_back(g.group);
  EXPECT_EQ(names, (std::vector<std::string>{"all", "split=test", "split=test camera=1", "split=test camera=2",
                                             "split=tune", "split=tune camera=1"}));
  const auto& test = table[1];
  EXPECT_EQ(test.clips, 4);
  EXPECT_DOUBLE_EQ(test.sensitivity, 0.5);
  EXPECT_DOUBLE_EQ(test.specificity, 0.5);
  EXPECT_DOUBLE_EQ(test.precision, 0.5);
  EXPECT_DOUBLE_EQ(test.f1, 0.5);
  EXPECT_DOUBLE_EQ(test.ordinary_hours, 1.0);
  EXPECT_DOUBLE_EQ(test.false_alarms_per_hour, 3.0);
  EXPECT_DOUBLE_EQ(table[2].specificity, 1.0);
  EXPECT_DOUBLE_EQ(table[3].false_alarms_per_hour, 6.0);
  const std::string md = oad2d::eval::benchmark_markdown(table, outcomes, {}, "t");
  EXPECT_NE(md.find("| split=test camera=2 | 2 | 0/1 (0.00)"), std::string::npos) << md;
}

TEST(VideoBenchmark, Sha256MatchesTheStandardTestVectors) {
  EXPECT_EQ(oad2d::eval::sha256_string("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(oad2d::eval::sha256_string(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  TempDir dir;
  write_text(dir.file("abc"), "abc");
  EXPECT_EQ(oad2d::eval::sha256_file(dir.file("abc")), oad2d::eval::sha256_string("abc"));
  EXPECT_THROW(oad2d::eval::sha256_file(dir.file("none")), oad2d::InputError);
  const std::string before = oad2d::eval::sha256_folders({dir.path()});
  write_text(dir.file("abc"), "abd");
  EXPECT_NE(oad2d::eval::sha256_folders({dir.path()}), before) << "a changed model file changes the key";
}

}  // namespace

namespace {

TEST(VideoScoring, PaperTablesOnVideoScoreConditionsAndTheBinaryTable) {
  auto outcome = [](const std::string& label, bool flagged, const std::string& condition) {
    ClipOutcome o;
    o.clip.label = label;
    o.status = ClipStatus::Judged;
    o.flagged = flagged;
    o.verdict_condition = condition;
    return o;
  };
  const std::vector<ClipOutcome> clips = {outcome("fall", true, "falling_down"), outcome("fall", false, ""),
                                          outcome("chest_pain", true, "chest_pain"), outcome("normal", false, ""),
                                          outcome("normal", true, "yawn"),           outcome("yawn", true, "yawn")};
  const auto t = oad2d::eval::paper_tables(clips, {"falling_down", "chest_pain"});
  // NTU-MC: true falling_down, falling_down, chest_pain, yawn; predicted falling_down, normal, chest_pain, yawn.
  EXPECT_EQ(t["table2"]["ntu_mc"]["clips"], 4);
  EXPECT_DOUBLE_EQ(t["table2"]["ntu_mc"]["accuracy"].get<double>(), 0.75);
  EXPECT_NEAR(t["table2"]["ntu_mc"]["macro_f1"].get<double>(), (2.0 / 3 + 1 + 1) / 3, 1e-12);
  EXPECT_EQ(t["table2"]["mc_half"]["clips"], 3);
  // Table 4: the 2 ordinary and 3 MC-Half clips; abnormal predicted for 3, right for 2.
  EXPECT_NEAR(t["table4"]["abnormal"]["precision"].get<double>(), 2.0 / 3, 1e-12);
  EXPECT_NEAR(t["table4"]["abnormal"]["recall"].get<double>(), 2.0 / 3, 1e-12);
  EXPECT_EQ(t["table4"]["normal"]["support"], 2);
  const std::string md = oad2d::eval::paper_tables_markdown(t);
  EXPECT_NE(md.find("| NTU-MC | 3 | 4 | 0.750 |"), std::string::npos) << md;
  EXPECT_TRUE(oad2d::eval::paper_tables({outcome("normal", false, "")}, {}).empty());
}

}  // namespace

namespace {

TEST(VideoManifest, IdsStayPlainFolderNamesAndAreUniqueAcrossNamedAndUnnamedRows) {
  TempDir dir;
  for (const char* f : {"a.mp4", "x_a.mp4", "..mp4"}) write_text(dir.file(f), "x");
  std::filesystem::create_directories(dir.file("y"));
  write_text(dir.file("y/a.mp4"), "x");
  write_text(dir.file("m.tsv"),
             "\xEF\xBB\xBFid\tpath\tlabel\n"  // a byte-order mark before the header
             "\ta.mp4\tnormal\n"              // unnamed: "a_2" (a later row names "a")
             "a\ty/a.mp4\tnormal\n"
             "a_3\ta.mp4\tnormal\n"
             "\ty/a.mp4\tnormal\n"            // unnamed: a, a_2 and a_3 are taken → a_4
             "a\ta.mp4\tnormal\n"             // named twice
             "..\ta.mp4\tnormal\n"            // would be the clips folder's parent
             "../../x\ta.mp4\tnormal\n"
             "x.partial\ta.mp4\tnormal\n"
             "\t..mp4\tnormal\n");            // stem "." → a plain name
  const auto m = oad2d::eval::read_video_manifest(dir.file("m.tsv"));
  std::vector<std::string> ids;
  for (const auto& c : m.clips) ids.push_back(c.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"a_2", "a", "a_3", "a_4", "clip."}));
  ASSERT_EQ(m.problems.size(), 4u);
  EXPECT_NE(m.problems[0].message.find("used twice"), std::string::npos);
  for (int k = 1; k < 4; ++k) EXPECT_NE(m.problems[k].message.find("not a plain name"), std::string::npos) << k;
  for (const auto& c : m.clips) EXPECT_TRUE(std::filesystem::path(c.path).is_absolute()) << c.path;
}

TEST(VideoScoring, LatencyNeedsAWindowThatSawTheEventAndASpanNeedsTimes) {
  // The only abnormal window starts after the event has ended: no latency.
  const Json late = {{"id", 0}, {"status", "judged"}, {"windows", {window(10, 14, true)}}};
  const Json verdict = {{"label", "abnormal"}, {"condition", "falling_down"}, {"person_id", 0}};
  const ClipOutcome o = oad2d::eval::score_clip(clip("fall", 3.0, 4.0), result_with(verdict, {late}, 20));
  EXPECT_TRUE(o.flagged);
  EXPECT_FALSE(o.latency_s.has_value());
  EXPECT_FALSE(o.span_offset_s.has_value()) << "a verdict without times has no span";
  // Rates with no denominator are null, not 0.
  const auto g = oad2d::eval::group_json(oad2d::eval::score_group("g", {&o}));
  EXPECT_TRUE(g["specificity"].is_null());
  EXPECT_TRUE(g["false_alarms_per_hour"].is_null());
  EXPECT_DOUBLE_EQ(g["sensitivity"].get<double>(), 1.0);
}

}  // namespace
