// Torch thread configuration takes effect, follows the thread policy, and OpenBLAS's own pool
// follows it too.
#include <gtest/gtest.h>

#include "oad2d/core/runtime.hpp"
#include "oad2d/nn/runtime.hpp"

TEST(TorchRuntime, DefaultIsOneIntraOpThread) {
  if (std::getenv("OAD2D_THREADS")) GTEST_SKIP() << "OAD2D_THREADS is set";
  EXPECT_EQ(oad2d::nn::configure_torch_threads(), 1);
  EXPECT_EQ(oad2d::nn::torch_threads(), 1);
}

TEST(TorchRuntime, ExplicitCountReachesLibTorchAndOpenBlas) {
  EXPECT_EQ(oad2d::nn::configure_torch_threads(2), 2);
  EXPECT_EQ(oad2d::nn::torch_threads(), 2);
  const bool openblas = oad2d::detect_blas().backend == "openblas";
  if (openblas) EXPECT_EQ(oad2d::nn::blas_threads(), 2);
  EXPECT_EQ(oad2d::nn::configure_torch_threads(1), 1);
  if (openblas) EXPECT_EQ(oad2d::nn::blas_threads(), 1);
}

TEST(TorchRuntime, AppliedPolicyIsRemembered) {
  oad2d::ThreadPolicy p;
  p.threads = 3;
  p.intra_op = 1;
  p.source = "--threads";
  EXPECT_EQ(oad2d::nn::apply_thread_policy(p), 1);
  EXPECT_EQ(oad2d::nn::policy_threads(), 3);
  EXPECT_EQ(oad2d::nn::applied_thread_policy().source, "--threads");
  EXPECT_EQ(oad2d::nn::torch_threads(), 1);
}
