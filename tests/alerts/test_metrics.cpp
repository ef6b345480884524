// Metrics' Prometheus text and the alert JSON / event log helpers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "oad2d/alerts/alert.hpp"
#include "oad2d/alerts/event_log.hpp"
#include "oad2d/alerts/metrics.hpp"
#include "oad2d/core/error.hpp"
#include "support/test_support.hpp"

namespace oad2d::alerts {
namespace {

TEST(Metrics, PrometheusTextHasHelpTypeAndEscapedLabels) {
  Metrics m;
  m.counter("oad2d_frames_total", "Frames read", {{"camera", "door"}}).add(3);
  m.counter("oad2d_frames_total", "ignored", {{"camera", "a\"b\\c\nd"}}).add(1);
  m.gauge("oad2d_people", "People in view").set(2);
  const std::string text = m.prometheus_text();
  EXPECT_NE(text.find("# HELP oad2d_frames_total Frames read\n# TYPE oad2d_frames_total counter\n"), std::string::npos);
  EXPECT_NE(text.find("oad2d_frames_total{camera=\"door\"} 3\n"), std::string::npos);
  EXPECT_NE(text.find("oad2d_frames_total{camera=\"a\\\"b\\\\c\\nd\"} 1\n"), std::string::npos);
  EXPECT_NE(text.find("# TYPE oad2d_people gauge\noad2d_people 2\n"), std::string::npos);
  EXPECT_EQ(m.value("oad2d_frames_total", {{"camera", "door"}}), 3);
  EXPECT_TRUE(std::isnan(m.value("oad2d_nothing")));
  EXPECT_THROW(m.counter("9bad", "x"), Error);
  EXPECT_THROW(m.counter("ok_name", "x", {{"bad-label", "v"}}), Error);
}

TEST(Metrics, ConcurrentAddsAreNotLost) {
  Metrics m;
  Metric& c = m.counter("oad2d_c_total", "c");
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 10000; ++i) c.add(1);
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(c.value(), 40000);
}

TEST(AlertJson, Iso8601AndFields) {
  EXPECT_EQ(iso8601_utc(0.25), "1970-01-01T00:00:00.250Z");
  EXPECT_EQ(iso8601_utc(1798189923.5), "2026-12-25T09:12:03.500Z");
  AlertEvent e;
  e.kind = "alert";
  e.event_id = "door-1";
  e.camera = "door";
  e.person_id = 2;
  e.condition = "falling_down";
  e.snapshot_jpeg = "foo";
  const auto with = alert_json(e, true);
  EXPECT_EQ(with["snapshot_jpeg_base64"], "Zm9v");
  EXPECT_TRUE(with["confidence"].is_null());
  EXPECT_FALSE(alert_json(e, false).contains("snapshot_jpeg_base64"));
}

TEST(EventLog, AppendsCompleteLinesAndSkipsATornLastOne) {
  test::TempDir tmp;
  const std::string path = tmp.file("sub/events.jsonl");
  {
    EventLog log(path, nullptr);
    AlertEvent e;
    e.kind = "alert";
    e.event_id = "a";
    log.publish(e);
    e.kind = "closed";
    log.publish(e);
    EXPECT_EQ(log.stats().sent, 2);
  }
  {
    EventLog again(path, nullptr);  // appends, never truncates
    AlertEvent e;
    e.kind = "alert";
    e.event_id = "b";
    again.publish(e);
  }
  std::ofstream(path, std::ios::app) << "{\"type\": \"al";  // a crash mid-write
  const auto lines = read_event_log(path);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0]["event_id"], "a");
  EXPECT_EQ(lines[1]["type"], "closed");
  EXPECT_EQ(lines[2]["event_id"], "b");
  std::ofstream(path, std::ios::app) << "\n{}\n";  // the torn line is now in the middle
  EXPECT_THROW(read_event_log(path), InputError);
}

TEST(EventLog, UnwritablePathIsAnInputError) {
  EXPECT_THROW(EventLog("/proc/oad2d-no/events.jsonl", nullptr), InputError);
}

}  // namespace
}  // namespace oad2d::alerts
