// MqttSink against a real broker: each test starts its own /usr/sbin/mosquitto on a free
// loopback port (skipped when Debian's mosquitto package is absent) and watches the topics
// with libmosquitto's own client. Every wait is a bounded poll on a condition.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <mosquitto.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "oad2d/alerts/mqtt_sink.hpp"
#include "oad2d/core/error.hpp"
#include "support/loopback.hpp"
#include "support/test_support.hpp"


namespace oad2d::alerts {
namespace {

using test::Broker;
using test::free_port;
using test::kMosquitto;
using test::Subscriber;
using test::Received;
using test::wait_for;
const std::string kJpeg("\xff\xd8\xff\xe0\x00\x10JFIF\x00\x01 not really a JPEG \x00\xff\xd9", 32);

AlertEvent event(const std::string& kind, const std::string& camera, int n) {
  AlertEvent e;
  e.kind = kind;
  e.camera = camera;
  e.event_id = camera + "-" + std::to_string(n);
  e.person_id = 3;
  e.condition = "falling_down";
  e.confidence = 0.9;
  e.explanation = "fell and stayed down";
  if (kind == "closed") e.close_reason = "normal again";
  return e;
}

class MqttSinkTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::access(kMosquitto, X_OK) != 0) GTEST_SKIP() << kMosquitto << " not installed (Debian package mosquitto)";
    port_ = free_port();
    ASSERT_GT(port_, 0);
  }
  void TearDown() override { broker_.reset(); }

  Broker& broker(bool persistent = false) {
    if (!broker_) broker_ = std::make_unique<Broker>(tmp_.path(), port_, persistent);
    return *broker_;
  }
  MqttOptions options() const {
    MqttOptions o;
    o.port = port_;
    o.keepalive_s = 5;
    o.reconnect_min_s = 0.1;
    o.reconnect_max_s = 0.4;
    return o;
  }

  test::TempDir tmp_;
  int port_ = -1;
  std::unique_ptr<Broker> broker_;
};

TEST_F(MqttSinkTest, AlertReachesEventSnapshotAlarmAndRetainedDiscovery) {
  ASSERT_TRUE(broker().start()) << broker().log();
  Subscriber live(port_);
  ASSERT_TRUE(live.wait_ready());
  MqttSink sink(options(), {"door"});
  ASSERT_TRUE(wait_for([&] { return sink.connected(); })) << sink.stats().last_error;
  ASSERT_TRUE(live.wait_count("oad2d/status", 1));
  EXPECT_EQ(live.last("oad2d/status").payload, "online");

  AlertEvent alert = event("alert", "door", 1);
  alert.snapshot_jpeg = kJpeg;
  sink.publish(alert);
  ASSERT_TRUE(live.wait_count("oad2d/door/event", 1));
  const auto json = nlohmann::json::parse(live.last("oad2d/door/event").payload);
  EXPECT_EQ(json["type"], "alert");
  EXPECT_EQ(json["camera"], "door");
  EXPECT_EQ(json["condition"], "falling_down");
  EXPECT_EQ(json["event_id"], "door-1");
  EXPECT_FALSE(json.contains("snapshot_jpeg_base64"));
  ASSERT_TRUE(live.wait_count("oad2d/door/snapshot", 1));
  EXPECT_EQ(live.last("oad2d/door/snapshot").payload, kJpeg);
  ASSERT_TRUE(live.wait_count("oad2d/door/alarm", 1));

  sink.publish(event("closed", "door", 1));
  ASSERT_TRUE(live.wait_count("oad2d/door/alarm", 2));
  const auto alarms = live.on("oad2d/door/alarm");
  EXPECT_EQ(alarms[0].payload, "ON");
  EXPECT_EQ(alarms[1].payload, "OFF");
  ASSERT_TRUE(live.wait_count("oad2d/door/event", 2));
  EXPECT_EQ(nlohmann::json::parse(live.last("oad2d/door/event").payload)["type"], "closed");

  sink.flush(5);
  const SinkStats st = sink.stats();
  EXPECT_EQ(st.sent, 5);  // alert: snapshot, event, alarm; closed: event, alarm
  EXPECT_EQ(st.queued, 0);
  EXPECT_EQ(st.failed, 0);
  EXPECT_EQ(st.dropped, 0);

  Subscriber late(port_);  // connects after the fact: only retained messages reach it
  ASSERT_TRUE(late.wait_ready());
  EXPECT_TRUE(late.wait_retained("oad2d/status", "online"));
  EXPECT_TRUE(late.wait_retained("oad2d/door/snapshot", kJpeg));
  EXPECT_TRUE(late.wait_retained("oad2d/door/alarm", "OFF"));
  ASSERT_TRUE(late.wait_count("homeassistant/binary_sensor/oad2d_door/config", 1));
  ASSERT_TRUE(late.wait_count("homeassistant/camera/oad2d_door/config", 1));
  const Received sensor = late.last("homeassistant/binary_sensor/oad2d_door/config");
  const Received camera = late.last("homeassistant/camera/oad2d_door/config");
  EXPECT_TRUE(sensor.retain);
  EXPECT_TRUE(camera.retain);
  const auto s = nlohmann::json::parse(sensor.payload);
  EXPECT_TRUE(s.contains("name"));
  EXPECT_EQ(s["unique_id"], "oad2d_door_alarm");
  EXPECT_EQ(s["state_topic"], "oad2d/door/alarm");
  EXPECT_EQ(s["payload_on"], "ON");
  EXPECT_EQ(s["payload_off"], "OFF");
  EXPECT_EQ(s["device_class"], "safety");
  EXPECT_EQ(s["availability_topic"], "oad2d/status");
  EXPECT_EQ(s["json_attributes_topic"], "oad2d/door/event");
  EXPECT_EQ(s["device"]["identifiers"], nlohmann::json::array({"oad2d_door"}));
  EXPECT_EQ(s["device"]["name"], "oad2d door");
  EXPECT_EQ(s["device"]["manufacturer"], "oad2d");
  const auto c = nlohmann::json::parse(camera.payload);
  EXPECT_TRUE(c.contains("name"));
  EXPECT_EQ(c["unique_id"], "oad2d_door_snapshot");
  EXPECT_EQ(c["topic"], "oad2d/door/snapshot");
  EXPECT_EQ(c["availability_topic"], "oad2d/status");
  EXPECT_EQ(c["device"], s["device"]);
}

TEST_F(MqttSinkTest, CameraStateIsRetainedAndAnUnlistedCameraGetsDiscovery) {
  ASSERT_TRUE(broker().start()) << broker().log();
  MqttSink sink(options(), {});
  sink.camera_state("cam", "reconnecting");
  ASSERT_TRUE(wait_for([&] { return sink.connected(); })) << sink.stats().last_error;
  sink.flush(5);
  EXPECT_EQ(sink.stats().sent, 1);
  EXPECT_EQ(sink.stats().queued, 0);
  Subscriber late(port_);
  ASSERT_TRUE(late.wait_ready());
  EXPECT_TRUE(late.wait_retained("oad2d/cam/status", "reconnecting"));
  EXPECT_TRUE(late.wait_count("homeassistant/binary_sensor/oad2d_cam/config", 1));
}

TEST_F(MqttSinkTest, QueuesWhileTheBrokerIsDownAndDeliversTheNewestOnceItIsUp) {
  // A persistent session of "watcher", saved by the broker's clean exit: the broker keeps the
  // sink's messages for it however fast the sink connects once the broker is back.
  Broker& b = broker(true);
  ASSERT_TRUE(b.start()) << b.log();
  {
    Subscriber watcher(port_, "watcher", false);
    ASSERT_TRUE(watcher.wait_ready());
  }
  b.stop(SIGTERM);

  MqttOptions o = options();
  o.max_queue = 8;
  MqttSink sink(o, {"door"});
  for (int i = 0; i < 1000; ++i) sink.publish(event("clip", "door", i));
  SinkStats st = sink.stats();
  EXPECT_EQ(st.dropped, 992);
  EXPECT_EQ(st.queued, 8);
  ASSERT_TRUE(wait_for([&] { return !sink.stats().last_error.empty(); }));
  EXPECT_NE(sink.stats().last_error.find("127.0.0.1:" + std::to_string(port_)), std::string::npos)
      << sink.stats().last_error;
  EXPECT_FALSE(sink.connected());

  ASSERT_TRUE(b.start()) << b.log();
  ASSERT_TRUE(wait_for([&] { return sink.connected(); })) << sink.stats().last_error;
  sink.flush(5);
  st = sink.stats();
  EXPECT_EQ(st.sent, 8);
  EXPECT_EQ(st.queued, 0);

  Subscriber watcher(port_, "watcher", false);
  ASSERT_TRUE(watcher.wait_count("oad2d/door/event", 8)) << b.log();
  const auto events = watcher.on("oad2d/door/event");
  ASSERT_EQ(events.size(), 8u);
  for (int i = 0; i < 8; ++i)
    EXPECT_EQ(nlohmann::json::parse(events[i].payload)["event_id"], "door-" + std::to_string(992 + i));
}

TEST_F(MqttSinkTest, ReconnectsAfterTheBrokerRestarts) {
  ASSERT_TRUE(broker().start()) << broker().log();
  MqttOptions o = options();
  o.qos = 0;  // the qos 0 path: counted when handed over
  MqttSink sink(o, {"door"});
  ASSERT_TRUE(wait_for([&] { return sink.connected(); })) << sink.stats().last_error;
  EXPECT_EQ(sink.connections(), 1);

  broker().stop(SIGKILL);
  ASSERT_TRUE(wait_for([&] { return !sink.connected(); }));
  ASSERT_TRUE(broker().start()) << broker().log();
  ASSERT_TRUE(wait_for([&] { return sink.connected(); })) << sink.stats().last_error;
  EXPECT_EQ(sink.connections(), 2);
  EXPECT_FALSE(sink.stats().last_error.empty());  // the outage stays on record

  Subscriber live(port_);
  ASSERT_TRUE(live.wait_ready());
  sink.publish(event("alert", "door", 7));
  ASSERT_TRUE(live.wait_count("oad2d/door/event", 1));
  EXPECT_EQ(nlohmann::json::parse(live.last("oad2d/door/event").payload)["event_id"], "door-7");
  EXPECT_TRUE(live.wait_count("oad2d/door/alarm", 1));
  EXPECT_TRUE(wait_for([&] { return sink.stats().sent == 2; }));
}

TEST_F(MqttSinkTest, DestroyingTheSinkPublishesOfflineRetained) {
  ASSERT_TRUE(broker().start()) << broker().log();
  Subscriber live(port_);
  ASSERT_TRUE(live.wait_ready());
  {
    MqttSink sink(options(), {"door"});
    ASSERT_TRUE(wait_for([&] { return sink.connected(); })) << sink.stats().last_error;
    ASSERT_TRUE(live.wait_count("oad2d/status", 1));
  }
  ASSERT_TRUE(live.wait_count("oad2d/status", 2));
  EXPECT_EQ(live.on("oad2d/status")[0].payload, "online");
  EXPECT_EQ(live.on("oad2d/status")[1].payload, "offline");
  Subscriber late(port_);
  ASSERT_TRUE(late.wait_ready());
  EXPECT_TRUE(late.wait_retained("oad2d/status", "offline"));
}

TEST(MqttSinkOptions, BadOptionsThrowUsageError) {
  auto make = [](auto edit) {
    MqttOptions o;
    o.port = 1;  // nothing is connected in this test: a bad option throws first
    edit(o);
    MqttSink sink(o, {"door"});
  };
  EXPECT_THROW(make([](MqttOptions& o) { o.port = 0; }), UsageError);
  EXPECT_THROW(make([](MqttOptions& o) { o.port = 65536; }), UsageError);
  EXPECT_THROW(make([](MqttOptions& o) { o.qos = 3; }), UsageError);
  EXPECT_THROW(make([](MqttOptions& o) { o.qos = -1; }), UsageError);
  EXPECT_THROW(make([](MqttOptions& o) { o.topic_prefix = ""; }), UsageError);
  EXPECT_THROW(make([](MqttOptions& o) { o.topic_prefix = "a/+"; }), UsageError);
  EXPECT_THROW(make([](MqttOptions& o) { o.topic_prefix = "a/#"; }), UsageError);
  EXPECT_THROW(make([](MqttOptions& o) { o.discovery_prefix = "ha/#"; }), UsageError);
  EXPECT_THROW(make([](MqttOptions& o) { o.keepalive_s = 3; }), UsageError);
  EXPECT_THROW(make([](MqttOptions& o) { o.max_queue = 0; }), UsageError);
  EXPECT_THROW(make([](MqttOptions& o) { o.reconnect_min_s = 0; }), UsageError);
  EXPECT_THROW(make([](MqttOptions& o) { o.reconnect_max_s = 0.1; }), UsageError);
  EXPECT_THROW(make([](MqttOptions& o) { o.password = "secret"; }), UsageError);
  EXPECT_NO_THROW(make([](MqttOptions& o) {
    o.discovery = false;
    o.discovery_prefix = "";
  }));
}

TEST(MqttTopics, SegmentAndDiscoveryId) {
  EXPECT_EQ(mqtt_topic_segment("a/b+c#d e"), "a_b_c_d_e");
  EXPECT_EQ(mqtt_topic_segment(""), "_");
  EXPECT_EQ(mqtt_topic_segment(std::string("t\tab\n\x01", 6)), "t_ab__");
  EXPECT_EQ(mqtt_topic_segment("küche"), "küche");                 // UTF-8 stays
  EXPECT_EQ(mqtt_topic_segment(std::string("k\xfc" "che")), "k_che");  // Latin-1 is not UTF-8
  EXPECT_EQ(mqtt_discovery_id("front door/küche"), "front_door_k__che");
  const auto configs = mqtt_discovery_configs(MqttOptions{}, "front door");
  ASSERT_EQ(configs.size(), 2u);
  EXPECT_EQ(configs[0].first, "homeassistant/binary_sensor/oad2d_front_door/config");
  EXPECT_EQ(configs[1].first, "homeassistant/camera/oad2d_front_door/config");
  const auto sensor = nlohmann::json::parse(configs[0].second);
  EXPECT_EQ(sensor["state_topic"], "oad2d/front_door/alarm");
  EXPECT_EQ(sensor["device"]["name"], "oad2d front door");
}

}  // namespace
}  // namespace oad2d::alerts
