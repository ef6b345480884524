// nn/distributed.hpp and nn/data_parallel_torch.hpp with real c10d stores and Gloo groups on
// loopback: the ranks are threads of this test (each its own TCPStore client and Gloo
// context, exactly as separate processes would have), and every bad set-up the header lists
// ends with its message within its timeout.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <future>
#include <map>
#include <thread>

#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include "oad2d/core/error.hpp"
#include "oad2d/nn/data_parallel_torch.hpp"
#include "oad2d/nn/distributed.hpp"
#include "oad2d/tokens/vqvae_net_torch.hpp"
#include "support/loopback.hpp"

namespace oad2d::nn {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

DistEnv env_of(int rank, int world, int port, double connect_timeout_s = 10) {
  DistEnv e;
  e.rank = rank;
  e.world = world;
  e.master_addr = "127.0.0.1";
  e.master_port = port;
  e.connect_timeout_s = connect_timeout_s;
  e.op_timeout_s = 20;
  return e;
}

// Runs `body(group)` on `world` ranks (threads) joined on a fresh port; returns each rank's value.
template <class F>
auto on_ranks(int world, F body) {
  const int port = oad2d::test::free_port();
  using R = decltype(body(std::declval<ProcessGroup&>()));
  std::vector<std::future<R>> futures;
  for (int r = 0; r < world; ++r)
    futures.push_back(std::async(std::launch::async, [=] {
      auto g = ProcessGroup::connect(env_of(r, world, port), "test", {{"k", 1}});
      return body(*g);
    }));
  std::vector<R> out;
  for (auto& f : futures) out.push_back(f.get());
  return out;
}

// ---- the environment ------------------------------------------------------------------------------

std::function<const char*(const char*)> env_map(std::map<std::string, std::string> m) {
  auto held = std::make_shared<std::map<std::string, std::string>>(std::move(m));
  return [held](const char* k) -> const char* {
    const auto it = held->find(k);
    return it == held->end() ? nullptr : it->second.c_str();
  };
}

TEST(DistEnv, ReadsTorchrunsVariables) {
  const DistEnv one = dist_env_from(env_map({}));
  EXPECT_FALSE(one.distributed());
  const DistEnv e = dist_env_from(env_map({{"WORLD_SIZE", "4"}, {"RANK", "3"}, {"LOCAL_RANK", "1"},
                                           {"MASTER_ADDR", "node0"}, {"MASTER_PORT", "29511"},
                                           {"OAD2D_DIST_CONNECT_TIMEOUT", "7.5"}, {"OAD2D_DIST_TIMEOUT", "60"},
                                           {"OAD2D_DIST_LOST_AFTER", "2"},
                                           {"TORCHELASTIC_USE_AGENT_STORE", "True"}, {"TORCHELASTIC_RESTART_COUNT", "2"}}));
  EXPECT_TRUE(e.agent_store);
  EXPECT_EQ(e.restart, 2);
  EXPECT_TRUE(e.distributed());
  EXPECT_EQ(e.rank, 3);
  EXPECT_EQ(e.world, 4);
  EXPECT_EQ(e.local_rank, 1);
  EXPECT_EQ(e.master_addr, "node0");
  EXPECT_EQ(e.master_port, 29511);
  EXPECT_DOUBLE_EQ(e.connect_timeout_s, 7.5);
  EXPECT_DOUBLE_EQ(e.op_timeout_s, 60);
  EXPECT_DOUBLE_EQ(e.lost_after_s, 2);
}

TEST(DistEnv, RefusesWhatTorchrunWouldNotSet) {
  const auto refused = [](std::map<std::string, std::string> m, const std::string& names) {
    try {
      dist_env_from(env_map(std::move(m)));
    } catch (const UsageError& e) {
      return std::string(e.what()).find(names) != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(refused({{"WORLD_SIZE", "two"}}, "WORLD_SIZE=two"));
  EXPECT_TRUE(refused({{"WORLD_SIZE", "2"}, {"RANK", "2"}, {"MASTER_ADDR", "a"}, {"MASTER_PORT", "1"}}, "RANK=2"));
  EXPECT_TRUE(refused({{"WORLD_SIZE", "2"}, {"RANK", "0"}, {"MASTER_PORT", "29500"}}, "MASTER_ADDR"));
  EXPECT_TRUE(refused({{"WORLD_SIZE", "2"}, {"RANK", "0"}, {"MASTER_ADDR", "a"}}, "MASTER_PORT"));
  EXPECT_TRUE(refused({{"WORLD_SIZE", "2"}, {"MASTER_ADDR", "a"}, {"MASTER_PORT", "70000"}}, "MASTER_PORT=70000"));
  EXPECT_TRUE(refused({{"OAD2D_DIST_TIMEOUT", "-1"}}, "OAD2D_DIST_TIMEOUT"));
  EXPECT_TRUE(refused({{"OAD2D_DIST_LOST_AFTER", "soon"}}, "OAD2D_DIST_LOST_AFTER"));
}

TEST(Shard, SplitsABatchContiguouslyInRankOrder) {
  for (int world : {1, 2, 3, 5})
    for (std::int64_t n : {0, 1, 4, 7, 32}) {
      std::int64_t next = 10;
      for (int r = 0; r < world; ++r) {
        const Shard s = shard_of(10, 10 + n, r, world);
        EXPECT_EQ(s.begin, next) << n << " items, rank " << r << " of " << world;
        EXPECT_GE(s.size(), n / world);
        EXPECT_LE(s.size(), n / world + 1);
        next = s.end;
      }
      EXPECT_EQ(next, 10 + n);
    }
}

// ---- collectives ------------------------------------------------------------------------------------

TEST(ProcessGroup, SumsAndSharesTheStore) {
  const auto results = on_ranks(3, [](ProcessGroup& g) {
    std::vector<double> v = {1.0 + g.rank(), 10.0};
    g.allreduce_sum(v, "test sum");
    // Rank r contributes r + 1 in every element.
    auto all = torch::full({2, 3}, static_cast<float>(g.rank() + 1));
    allreduce_sum(g, all);
    g.add("counter", g.rank() + 1);
    g.barrier("after add");
    const auto count = std::stoll(g.try_get("counter").value_or("-1"));
    EXPECT_FALSE(g.try_get("absent").has_value());
    return std::make_tuple(v, all, count);
  });
  for (const auto& [v, all, count] : results) {
    EXPECT_EQ(v, (std::vector<double>{6.0, 30.0}));
    EXPECT_TRUE(torch::equal(all, torch::full({2, 3}, 6.f)));
    EXPECT_EQ(count, 6);  // 1 + 2 + 3, every rank's add seen after the barrier
  }
}

TEST(ProcessGroup, GradientsAreTheWeightedSumAndUntouchedOnesStayUndefined) {
  const auto results = on_ranks(2, [](ProcessGroup& g) {
    auto used = torch::zeros({3}, torch::requires_grad());
    auto unused = torch::zeros({2}, torch::requires_grad());
    auto some = torch::zeros({1}, torch::requires_grad());  // has a gradient on rank 1 only
    auto loss = (used * static_cast<float>(g.rank() + 1)).sum();
    if (g.rank() == 1) loss = loss + 5 * some.sum();
    loss.backward();
    const double weight = g.rank() == 0 ? 0.25 : 0.75;
    allreduce_gradients(g, {used, unused, some}, weight);
    return std::make_tuple(used.grad().clone(), unused.grad().defined(), some.grad().clone());
  });
  for (const auto& [used, unused_defined, some] : results) {
    EXPECT_TRUE(torch::allclose(used, torch::full({3}, 0.25f * 1 + 0.75f * 2)));
    EXPECT_FALSE(unused_defined);
    EXPECT_TRUE(torch::allclose(some, torch::full({1}, 0.75f * 5)));
  }
}

TEST(ProcessGroup, MetricsAreTheWeightedSum) {
  const auto results = on_ranks(2, [](ProcessGroup& g) {
    return reduce_metrics(g, {{"loss", g.rank() == 0 ? 1.0 : 3.0}}, 0.5);
  });
  for (const auto& m : results) EXPECT_DOUBLE_EQ(m.at("loss"), 2.0);
}

TEST(ProcessGroup, BroadcastGivesEveryRankRankZerosWeights) {
  const auto results = on_ranks(2, [](ProcessGroup& g) {
    torch::manual_seed(100 + g.rank());
    torch::nn::Linear lin(4, 3);
    broadcast_module(g, *lin);
    return lin->weight.clone();
  });
  EXPECT_TRUE(torch::equal(results[0], results[1]));
}

TEST(ProcessGroup, QuantizerResetRowsOfRanksAreThoseOfTheWholeBatch) {
  namespace tk = oad2d::tokens::detail;
  for (const std::int64_t n : {5, 40}) {  // fewer rows than codes (tiled with noise), and more
    const std::int64_t k = 16, d = 3;
    torch::manual_seed(9);
    const auto whole = torch::randn({n, d});
    torch::manual_seed(77);
    const auto expected = tk::random_rows(whole, k);
    const auto results = on_ranks(2, [&](ProcessGroup& g) {
      const Shard s = shard_of(0, n, g.rank(), 2);
      tk::QuantizerRanks ranks;
      ranks.sum = [&g](torch::Tensor& t) { allreduce_sum(g, t); };
      ranks.first_row = s.begin;
      ranks.global_rows = n;
      auto stats = torch::full({k, 2}, static_cast<float>(g.rank() + 1));
      // One generator state on both ranks, as in training (these ranks are threads of one
      // process: each gets a generator of its own, seeded as the default one was).
      auto rows = tk::random_rows_of_ranks(whole.narrow(0, s.begin, s.size()), k, ranks, &stats,
                                           at::detail::createCPUGenerator(77));
      return std::make_pair(rows, stats);
    });
    for (const auto& [rows, stats] : results) {
      EXPECT_TRUE(torch::equal(rows, expected)) << n << " rows";
      EXPECT_TRUE(torch::equal(stats, torch::full({k, 2}, 3.f)));
    }
  }
}

TEST(ProcessGroup, JoinsTheStoreOfTorchrunsAgent) {
  // torchrun's agent serves the store (TORCHELASTIC_USE_AGENT_STORE=True): here the test does.
  const int port = oad2d::test::free_port();
  c10d::TCPStoreOptions so;
  so.port = static_cast<std::uint16_t>(port);
  so.isServer = true;
  so.waitWorkers = false;
  const auto agent = c10::make_intrusive<c10d::TCPStore>("127.0.0.1", so);
  std::vector<std::future<double>> ranks;
  for (int r = 0; r < 2; ++r)
    ranks.push_back(std::async(std::launch::async, [=] {
      DistEnv e = env_of(r, 2, port);
      e.agent_store = true;
      e.restart = 3;
      auto g = ProcessGroup::connect(e, "test", {});
      std::vector<double> v = {1.0};
      g->allreduce_sum(v, "test sum");
      return v[0];
    }));
  for (auto& f : ranks) EXPECT_EQ(f.get(), 2.0);
  EXPECT_TRUE(agent->check({"oad2d/3/rank/0"}));  // this attempt's keys, apart from other attempts'
}

// ---- bad set-ups end with a message, in time ------------------------------------------------------

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ProcessGroupSetup, APortInUseIsNamedAtOnce) {
  const int port = oad2d::test::free_port();
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  const auto t0 = Clock::now();
  const std::string err = error_of([&] { ProcessGroup::connect(env_of(0, 2, port), "test", {}); });
  ::close(fd);
  EXPECT_NE(err.find("port " + std::to_string(port)), std::string::npos) << err;
  EXPECT_NE(err.find("in use"), std::string::npos) << err;
  EXPECT_LT(seconds_since(t0), 5.0);
}

TEST(ProcessGroupSetup, ARankThatNeverArrivesIsNamedAfterTheTimeout) {
  const auto t0 = Clock::now();
  const std::string err =
      error_of([&] { ProcessGroup::connect(env_of(0, 3, oad2d::test::free_port(), 1.5), "test", {}); });
  EXPECT_NE(err.find("rank(s) 1, 2 did not arrive within 1.5 s"), std::string::npos) << err;
  EXPECT_LT(seconds_since(t0), 10.0);
}

TEST(ProcessGroupSetup, NobodyAtMasterAddrIsNamedAfterTheTimeout) {
  const auto t0 = Clock::now();
  const std::string err =
      error_of([&] { ProcessGroup::connect(env_of(1, 2, oad2d::test::free_port(), 1.5), "test", {}); });
  EXPECT_NE(err.find("cannot reach the rendezvous at 127.0.0.1:"), std::string::npos) << err;
  EXPECT_LT(seconds_since(t0), 15.0);
}

TEST(ProcessGroupSetup, MismatchedWorldSizesConfigsAndDuplicateRanksAreRefused) {
  const auto pair = [](DistEnv a, nlohmann::json ka, DistEnv b, nlohmann::json kb) {
    auto fa = std::async(std::launch::async, [=] { return error_of([&] { ProcessGroup::connect(a, "test", ka); }); });
    auto fb = std::async(std::launch::async, [=] { return error_of([&] { ProcessGroup::connect(b, "test", kb); }); });
    return std::make_pair(fa.get(), fb.get());
  };
  int port = oad2d::test::free_port();
  auto [w0, w1] = pair(env_of(0, 2, port, 2), {}, env_of(1, 3, port, 2), {});
  EXPECT_NE(w0.find("rank 1 was started with WORLD_SIZE=3, this rank with 2"), std::string::npos) << w0;
  EXPECT_NE(w1.find("rank 1 of 3"), std::string::npos) << w1;  // rank 0 refused; this one learns it

  port = oad2d::test::free_port();
  auto [c0, c1] = pair(env_of(0, 2, port), {{"lr", 1}}, env_of(1, 2, port), {{"lr", 2}});
  EXPECT_NE(c0.find("another configuration"), std::string::npos) << c0;
  EXPECT_NE(c1.find("another configuration"), std::string::npos) << c1;

  port = oad2d::test::free_port();
  auto server = std::async(std::launch::async,
                           [=] { return error_of([&] { ProcessGroup::connect(env_of(0, 3, port, 3), "test", {}); }); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto d1 = std::async(std::launch::async,
                       [=] { return error_of([&] { ProcessGroup::connect(env_of(1, 3, port, 3), "test", {}); }); });
  auto d2 = std::async(std::launch::async,
                       [=] { return error_of([&] { ProcessGroup::connect(env_of(1, 3, port, 3), "test", {}); }); });
  const std::string e1 = d1.get(), e2 = d2.get();
  EXPECT_TRUE(e1.find("another process was started with RANK=1") != std::string::npos ||
              e2.find("another process was started with RANK=1") != std::string::npos)
      << e1 << " / " << e2;
  EXPECT_NE(server.get(), "");  // rank 2 never came
}

}  // namespace
}  // namespace oad2d::nn
