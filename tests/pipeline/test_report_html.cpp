#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/pipeline/report_html.hpp"
#include "support/test_support.hpp"

namespace oad2d::pipeline {
namespace {

TEST(ReportHtml, Base64MatchesRfc4648Vectors) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foob"), "Zm9vYg==");
  EXPECT_EQ(base64_encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64_encode(std::string("\xff\x00\xfe", 3)), "/wD+");
}

TEST(ReportHtml, EscapesText) {
  EXPECT_EQ(html_escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
}

nlohmann::json sample_result() {
  nlohmann::json window1 = {{"start_s", 0.0}, {"end_s", 4.0}, {"description", "a person walks forward"},
                            {"label", "normal"}, {"condition", nullptr}, {"confidence", 0.9},
                            {"explanation", "walking"}, {"backend", "text"}};
  nlohmann::json window2 = {{"start_s", 2.0}, {"end_s", 6.0},
                            {"description", "a person falls down </script><b>bold</b>"},
                            {"label", "abnormal"}, {"condition", "falling_down"}, {"confidence", 0.97},
                            {"explanation", "fell"}, {"backend", "text"}};
  nlohmann::json person = {{"id", 0}, {"first_s", 0.0}, {"last_s", 6.0}, {"frames_seen", 120},
                           {"inferred_joint_fraction", 0.1},
                           {"verdict", {{"label", "abnormal"}, {"condition", "falling_down"}, {"confidence", 0.97},
                                        {"explanation", "Person #0 fell."}, {"start_s", 2.0}, {"end_s", 6.0}}},
                           {"windows", {window1, window2}}};
  return {{"video", {{"path", "clip.mp4"}, {"width", 640}, {"height", 480}, {"fps", 20.0}, {"frames", 120},
                     {"duration_s", 6.0}}},
          {"verdict", {{"label", "abnormal"}, {"condition", "falling_down"}, {"confidence", 0.97},
                       {"person_id", 0}, {"start_s", 2.0}, {"end_s", 6.0}, {"explanation", "Person #0 fell."}}},
          {"people", {person}},
          {"message", "1 person found, 1 judged."},
          {"oad2d_version", "0.1.0"}};
}

ReportPersonMedia sample_media() {
  ReportPersonMedia m;
  m.id = 0;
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
  const std::string html = render_report_html(sample_result(), {sample_media()});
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
  nlohmann::json r = {{"video", {{"path", "empty.avi"}, {"duration_s", 3.0}}},
                      {"verdict", {{"label", "unknown"}, {"explanation", "No person was found in the video."}}},
                      {"people", nlohmann::json::array()},
                      {"message", "No person was found in the video."}};
  const std::string html = render_report_html(r, {});
  EXPECT_NE(html.find("No verdict"), std::string::npos);
  EXPECT_NE(html.find("No person was found in the video."), std::string::npos);
}

TEST(ReportHtml, WrittenAtomically) {
  test::TempDir dir;
  const std::string path = dir.path() + "/report.html";
  write_report_html(path, sample_result(), {sample_media()});
  EXPECT_EQ(read_file(path), render_report_html(sample_result(), {sample_media()}));
}

}  // namespace
}  // namespace oad2d::pipeline
