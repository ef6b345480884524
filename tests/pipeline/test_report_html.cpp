#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/pipeline/report_html.hpp"
#include "support/test_support.hpp"

namespace oad2d::pipeline {
namespace {

TEST(ReportHtml, EscapesText) {
  EXPECT_EQ(html_escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
}

detect::WindowVerdict window(double a, double b, const std::string& description, const std::string& label,
                             const std::string& condition, double confidence, const std::string& explanation) {
  detect::WindowVerdict w;
  w.start_s = a;
  w.end_s = b;
  w.description = description;
  w.backend = "text";
  w.verdict.label = label;
  w.verdict.condition = condition;
  w.verdict.confidence = confidence;
  w.verdict.p_abnormal = label == "abnormal" ? confidence : 1 - confidence;
  w.verdict.explanation = explanation;
  return w;
}

ReportPersonMedia sample_media();

AnalyzeResult sample_result() {
  PersonResult person;
  person.id = 0;
  person.first_s = 0;
  person.last_s = 6;
  person.frames_seen = 120;
  person.inferred_joint_fraction = 0.1;
  detect::PersonVerdict& v = person.verdict;
  v.person_id = 0;
  v.judged = true;
  v.backend = "text";
  v.windows = {window(0, 4, "a person walks forward", "normal", "", 0.9, "walking"),
               window(2, 6, "a person falls down </script><b>bold</b>", "abnormal", "falling_down", 0.97, "fell")};
  v.verdict = v.windows[1].verdict;
  v.verdict.explanation = "Person #0 fell.";
  v.start_s = 2;
  v.end_s = 6;
  person.media = sample_media();
  AnalyzeResult r;
  r.video.path = "clip.mp4";
  r.video.width = 640;
  r.video.height = 480;
  r.video.fps = 20;
  r.video.frames = 120;
  r.video.duration_s = 6;
  r.people.push_back(person);
  r.verdict = detect::scene_verdict({person.verdict}, "nobody");
  r.message = "1 person found, 1 judged.";
  return r;
}

ReportPersonMedia sample_media() {
  ReportPersonMedia m;
  m.fps = 20;
  m.start_s = 0;
  // 3 frames: the pelvis at height 1.0, 0.9, 0.5 m, moving 0.1 m/frame in x; feet at 0.
  for (int t = 0; t < 3; ++t)
    for (int j = 0; j < 22; ++j) {
      const bool foot = j == 7 || j == 8 || j == 10 || j == 11;
      m.joints.push_back(j == 0 ? 0.1f * t : 0.0f);
      m.joints.push_back(j == 0 ? (t == 0 ? 1.0f : t == 1 ? 0.9f : 0.5f) : (foot ? 0.0f : 0.8f));
      m.joints.push_back(0.0f);
    }
  m.thumbnails.push_back({2.5, std::string("\xff\xd8\xff\xe0jpeg", 8)});
  return m;
}

TEST(ReportHtml, RootSeriesHeightAndSpeed) {
  const RootSeries s = root_series(sample_media());
  ASSERT_EQ(s.time_s.size(), 3u);
  EXPECT_NEAR(s.time_s[2], 0.1, 1e-12);
  EXPECT_NEAR(s.height_m[0], 1.0, 1e-6);
  EXPECT_NEAR(s.height_m[2], 0.5, 1e-6);
  // Centred differences: 0.1 m per 1/20 s = 2 m/s everywhere.
  for (double v : s.speed_mps) EXPECT_NEAR(v, 2.0, 1e-5);
}

TEST(ReportHtml, PageCarriesVerdictWindowsMediaAndIsSafe) {
  const std::string html = render_report_html(sample_result());
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("Abnormal behaviour: falling down"), std::string::npos);
  EXPECT_NE(html.find("a person walks forward"), std::string::npos);
  // A description cannot inject markup or close a script element.
  EXPECT_EQ(html.find("<b>bold</b>"), std::string::npos);
  EXPECT_NE(html.find("&lt;/script&gt;&lt;b&gt;bold&lt;/b&gt;"), std::string::npos);
  // Thumbnail as a data URI, the viewer's joints inline, both plots.
  EXPECT_NE(html.find("data:image/jpeg;base64," + base64_encode(std::string("\xff\xd8\xff\xe0jpeg", 8))),
            std::string::npos);
  EXPECT_NE(html.find("\"joints\":["), std::string::npos);
  EXPECT_NE(html.find("Root height"), std::string::npos);
  EXPECT_NE(html.find("Horizontal speed"), std::string::npos);
  // Offline: nothing is fetched from elsewhere.
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("src='http"), std::string::npos);
  // Every <script> opened is closed exactly once.
  std::size_t opens = 0, closes = 0;
  for (std::size_t p = html.find("<script"); p != std::string::npos; p = html.find("<script", p + 1)) ++opens;
  for (std::size_t p = html.find("</script>"); p != std::string::npos; p = html.find("</script>", p + 1)) ++closes;
  EXPECT_EQ(opens, closes);
  EXPECT_EQ(opens, 2u);
}

TEST(ReportHtml, NobodyFoundStillRendersAVerdict) {
  AnalyzeResult r;
  r.video.path = "empty.avi";
  r.video.duration_s = 3;
  r.message = "No person was found in the video.";
  r.verdict = detect::scene_verdict({}, r.message);
  const std::string html = render_report_html(r);
  EXPECT_NE(html.find("No verdict"), std::string::npos);
  EXPECT_NE(html.find("No person was found in the video."), std::string::npos);
}

TEST(ReportHtml, AnLlmWindowShowsNoConfidenceRatherThanZero) {
  AnalyzeResult r = sample_result();
  r.people[0].verdict.windows[0].verdict.confidence = std::nan("");
  const std::string html = render_report_html(r);
  EXPECT_NE(html.find("<td>–</td>"), std::string::npos);
  EXPECT_EQ(html.find("<td>0.00</td>"), std::string::npos);
}

TEST(ReportHtml, WrittenAtomically) {
  test::TempDir dir;
  const std::string path = dir.path() + "/report.html";
  write_report_html(path, sample_result());
  EXPECT_EQ(read_file(path), render_report_html(sample_result()));
}

}  // namespace
}  // namespace oad2d::pipeline
