// The thread policy: precedence (--threads, OAD2D_THREADS, default), 0 = every core, the
// streaming / bulk split of intra-op threads, and bad values named.
#include <gtest/gtest.h>

#include "oad2d/core/error.hpp"
#include "oad2d/core/runtime.hpp"
#include "oad2d/core/thread_policy.hpp"

using oad2d::resolve_thread_policy;
using oad2d::Workload;

TEST(ThreadPolicy, DefaultIsEveryCoreWithOneIntraOpThreadWhenStreaming) {
  const auto s = resolve_thread_policy(std::nullopt, nullptr, Workload::Streaming, 8, 8);
  EXPECT_EQ(s.threads, 8);
  EXPECT_EQ(s.intra_op, 1);
  EXPECT_EQ(s.source, "default");
  const auto b = resolve_thread_policy(std::nullopt, nullptr, Workload::Bulk, 8, 8);
  EXPECT_EQ(b.threads, 8);
  EXPECT_EQ(b.intra_op, 8);
}

TEST(ThreadPolicy, BulkDefaultTakesTheIdleCoresOnly) {
  const auto b = resolve_thread_policy(std::nullopt, nullptr, Workload::Bulk, 8, 5);
  EXPECT_EQ(b.threads, 5);
  EXPECT_EQ(b.intra_op, 5);
  EXPECT_EQ(b.source, "default (5 idle cores of 8)");
  EXPECT_EQ(resolve_thread_policy(std::nullopt, nullptr, Workload::Bulk, 8, 0).threads, 1);  // at least one
  EXPECT_EQ(resolve_thread_policy(std::nullopt, nullptr, Workload::Bulk, 8, 12).threads, 8);
  // An explicit count is not second-guessed.
  EXPECT_EQ(resolve_thread_policy(8, nullptr, Workload::Bulk, 8, 1).threads, 8);
  // Streaming work is shared in coarse tasks: every core, whatever the load.
  EXPECT_EQ(resolve_thread_policy(std::nullopt, nullptr, Workload::Streaming, 8, 1).threads, 8);
}

TEST(ThreadPolicy, IdleCoresAreWithinTheMachine) {
  const int idle = oad2d::idle_cores_now(0.05);
  EXPECT_GE(idle, 1);
  EXPECT_LE(idle, oad2d::hardware_threads());
}

TEST(ThreadPolicy, FlagBeatsEnvironmentBeatsDefault) {
  EXPECT_EQ(resolve_thread_policy(3, "5", Workload::Bulk, 8, 8).threads, 3);
  EXPECT_EQ(resolve_thread_policy(3, "5", Workload::Bulk, 8, 8).source, "--threads");
  const auto e = resolve_thread_policy(std::nullopt, "5", Workload::Bulk, 8, 8);
  EXPECT_EQ(e.threads, 5);
  EXPECT_EQ(e.intra_op, 5);
  EXPECT_EQ(e.source, "OAD2D_THREADS");
  EXPECT_EQ(resolve_thread_policy(std::nullopt, "5", Workload::Streaming, 8, 8).intra_op, 1);
  EXPECT_EQ(resolve_thread_policy(std::nullopt, "", Workload::Streaming, 8, 8).source, "default");
}

TEST(ThreadPolicy, ZeroMeansEveryCore) {
  EXPECT_EQ(resolve_thread_policy(0, nullptr, Workload::Bulk, 6, 6).threads, 6);
  EXPECT_EQ(resolve_thread_policy(std::nullopt, "0", Workload::Streaming, 6, 6).threads, 6);
}

TEST(ThreadPolicy, BadValuesAreUsageErrorsNamingTheirSource) {
  for (const char* bad : {"x", "-1", "2.5", "3 ", "99999999999"}) {
    try {
      resolve_thread_policy(std::nullopt, bad, Workload::Streaming, 2, 2);
      FAIL() << "accepted OAD2D_THREADS=" << bad;
    } catch (const oad2d::UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("OAD2D_THREADS"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(resolve_thread_policy(-2, nullptr, Workload::Streaming, 2, 2), oad2d::UsageError);
  EXPECT_THROW(resolve_thread_policy(100000, nullptr, Workload::Streaming, 2, 2), oad2d::UsageError);
}
