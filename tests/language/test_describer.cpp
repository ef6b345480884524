// Describer (describer.hpp): batched window descriptions equal describing each window alone,
// the window plan, model identity, and errors. A tiny VQ-VAE is trained by the CLI on a tiny
// synthetic corpus; the M2T model has fresh weights (what is tested is the plumbing, not the
// captions).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "oad2d/core/error.hpp"
#include "oad2d/language/describer.hpp"
#include "oad2d/language/m2t_model.hpp"
#include "oad2d/motion/humanml3d_io.hpp"
#include "oad2d/motion/vertical_course.hpp"
#include "oad2d/synth/generator.hpp"
#include "oad2d/motion/windows.hpp"
#include "oad2d/nn/checkpoint.hpp"
#include "oad2d/tokens/vqvae.hpp"
#include "support/rising_m2t.hpp"
#include "support/test_support.hpp"

namespace fs = std::filesystem;
namespace lang = oad2d::language;
using oad2d::test::run_cli;

namespace {

lang::Vocabulary tiny_vocab() {
  std::vector<lang::TaggedWords> caps = {
      lang::split_tagged_tokens({"a/DET", "person/NOUN", "walk/VERB", "forward/ADV"}),
      lang::split_tagged_tokens({"a/DET", "man/NOUN", "jump/VERB"}),
      lang::split_tagged_tokens({"someone/PRON", "wave/VERB", "both/DET", "hand/NOUN"})};
  return lang::Vocabulary::build(caps);
}

void save_fresh_m2t(const std::string& dir, int motion_codes, std::uint64_t seed) {
  lang::M2TConfig c;
  c.motion_codes = motion_codes;
  c.d_model = 32;
  c.heads = 4;
  c.encoder_layers = 1;
  c.decoder_layers = 1;
  c.ffn = 48;
  c.max_motion_len = 64;
  c.max_text_len = 12;
  auto vocab = tiny_vocab();
  c.vocab_size = vocab.size();
  lang::M2TModel m(c, vocab, seed);
  fs::create_directories(dir);
  m.save(dir + "/model.pt", {{"seed", seed}});
}

class DescriberTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new oad2d::test::TempDir();
    data_ = dir_->file("synth");
    vq_ = dir_->file("vq");
    m2t_ = dir_->file("m2t");
    auto r = oad2d::test::make_tiny_corpus_and_vqvae(data_, vq_, 6, 3);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    save_fresh_m2t(m2t_, 32, 11);
    ok_ = true;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (!ok_) GTEST_SKIP() << "fixture models not built";
  }
  static oad2d::motion::Features clip(const std::string& id) {
    return oad2d::motion::load_features_npy(data_ + "/new_joint_vecs/" + id + ".npy");
  }
  static oad2d::test::TempDir* dir_;
  static std::string data_, vq_, m2t_;
  static bool ok_;
};

oad2d::test::TempDir* DescriberTest::dir_ = nullptr;
std::string DescriberTest::data_, DescriberTest::vq_, DescriberTest::m2t_;
bool DescriberTest::ok_ = false;

}  // namespace

TEST_F(DescriberTest, BatchedWindowsEqualEachWindowAlone) {
  auto d = lang::Describer::load(m2t_, vq_);
  d.set_batch_size(3);  // several chunks, the last one partial
  EXPECT_EQ(d.batch_size(), 3);
  const auto f = clip("000000");
  ASSERT_GT(f.frames, 40);
  const auto out = d.describe(f, 1.0, 0.5);
  const auto plan = d.plan(f.frames, 1.0, 0.5);
  ASSERT_EQ(out.size(), plan.size());
  ASSERT_GT(out.size(), 3u);
  const auto& model = d.m2t();
  const auto opts = model.default_decode_options();
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto& w = out[i];
    EXPECT_EQ(w.begin_row, plan[i].first) << i;
    EXPECT_EQ(w.end_row, plan[i].second) << i;
    EXPECT_DOUBLE_EQ(w.start_s, plan[i].first / 20.0) << i;
    EXPECT_DOUBLE_EQ(w.end_s, plan[i].second / 20.0) << i;
    const auto tok = d.vqvae().encode(oad2d::motion::slice_frames(f, {w.begin_row, w.end_row}));
    EXPECT_EQ(w.tokens, std::vector<int>(tok.begin(), tok.end())) << i;
    const auto h = model.describe(w.tokens, opts);
    EXPECT_EQ(w.words, model.words(h.tokens)) << i;
    EXPECT_EQ(w.text, model.readable(h.tokens)) << i;
    EXPECT_NEAR(w.log_prob, h.log_prob, 1e-3 * (1 + std::abs(h.log_prob))) << i;
    EXPECT_LT(w.log_prob, 0) << i;
  }
  // The batch size changes nothing.
  d.set_batch_size(32);
  const auto again = d.describe(f, 1.0, 0.5);
  ASSERT_EQ(again.size(), out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(again[i].words, out[i].words) << i;
    EXPECT_EQ(again[i].tokens, out[i].tokens) << i;
  }
}

TEST_F(DescriberTest, BeamSearchAndCallerWindows) {
  const auto d = lang::Describer::load(m2t_, vq_);
  const auto f = clip("000001");
  ASSERT_GT(f.frames, 20);
  const std::vector<std::pair<std::int64_t, std::int64_t>> rows = {{0, 20}, {5, f.frames}, {f.frames - 3, f.frames}};
  const auto out = d.describe_rows(f, rows, 3, 0.6);
  ASSERT_EQ(out.size(), 3u);
  auto opts = d.m2t().default_decode_options();
  opts.beam = 3;
  opts.length_penalty = 0.6;
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].begin_row, rows[i].first);
    EXPECT_EQ(out[i].end_row, rows[i].second);
    auto window_opts = opts;  // a descent's rising words are banned (the direction guard)
    for (const auto& lemma : out[i].excluded_words) window_opts.banned.push_back(d.m2t().vocabulary().id(lemma));
    const auto h = d.m2t().describe(out[i].tokens, window_opts);
    EXPECT_EQ(out[i].words, d.m2t().words(h.tokens)) << i;
    EXPECT_DOUBLE_EQ(out[i].log_prob, h.log_prob) << i;
  }
  EXPECT_EQ(out[2].tokens.size(), 1u);  // 3 rows → one token of 4 rows (padded)
  // Whole motion: window <= 0, or longer than the motion.
  EXPECT_EQ(d.plan(f.frames, 0, 0), (std::vector<std::pair<std::int64_t, std::int64_t>>{{0, f.frames}}));
  EXPECT_EQ(d.describe(f, 1000, 0).size(), 1u);
  EXPECT_TRUE(d.describe(oad2d::motion::Features{}, 2.0, 1.0).empty());
}

TEST_F(DescriberTest, IdentityNamesTheModelFiles) {
  const auto d = lang::Describer::load(m2t_, vq_);
  const auto m = oad2d::nn::file_info(m2t_ + "/model.pt");
  EXPECT_EQ(d.m2t_identity().dir, m2t_);
  EXPECT_EQ(d.m2t_identity().file, m2t_ + "/model.pt");
  EXPECT_EQ(d.m2t_identity().bytes, fs::file_size(m2t_ + "/model.pt"));
  EXPECT_EQ(d.m2t_identity().crc32, m.crc32);
  EXPECT_EQ(d.vqvae_identity().bytes, fs::file_size(vq_ + "/model.pt"));
  EXPECT_EQ(d.vqvae_identity().crc32, oad2d::nn::file_info(vq_ + "/model.pt").crc32);
  const auto j = d.identity_json();
  EXPECT_EQ(j["m2t"]["crc32"], m.crc32);
  EXPECT_EQ(j["vqvae"]["dir"], vq_);
  EXPECT_EQ(j["m2t_seed"], 11);
  EXPECT_EQ(d.frames_per_token(), 4);
}

TEST_F(DescriberTest, BadInputsAndModels) {
  const auto d = lang::Describer::load(m2t_, vq_);
  auto f = clip("000002");
  EXPECT_THROW(d.describe(f, 2.0, 1.0, 0), oad2d::UsageError);
  EXPECT_THROW(d.describe(f, 2.0, 1.0, 1, -1), oad2d::UsageError);
  EXPECT_THROW(d.describe(f, std::numeric_limits<double>::quiet_NaN(), 1.0), oad2d::UsageError);
  EXPECT_THROW(d.describe(f, 0.01, 1.0), oad2d::UsageError);  // shorter than one row
  EXPECT_THROW(d.describe_rows(f, {{0, f.frames + 1}}), oad2d::UsageError);
  EXPECT_THROW(d.describe_rows(f, {{4, 4}}), oad2d::UsageError);
  auto wrong = f;
  wrong.data.pop_back();
  EXPECT_THROW(d.describe(wrong, 2.0, 1.0), oad2d::InputError);
  auto copy = lang::Describer::load(m2t_, vq_);
  EXPECT_THROW(copy.set_batch_size(0), oad2d::UsageError);

  EXPECT_THROW(lang::Describer::load(dir_->file("nothing"), vq_), oad2d::InputError);
  EXPECT_THROW(lang::Describer::load(m2t_, dir_->file("nothing")), oad2d::InputError);
  const std::string other = dir_->file("m2t16");
  save_fresh_m2t(other, 16, 1);  // made for a 16-code tokenizer; the VQ-VAE has 32
  try {
    lang::Describer::load(other, vq_);
    FAIL() << "loaded a mismatching model";
  } catch (const oad2d::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("m2t16"), std::string::npos) << e.what();
  }
}

// A descent is never put in words of rising (issue #20). A fresh model whose words are only
// rising lemmas and a few others says some of them for any motion; for a generated sit-down
// (the pelvis only goes down) the guard must decode again without them, and must leave a
// stand-up's words alone.
TEST_F(DescriberTest, ADescentIsNeverDescribedAsRising) {
  namespace sy = oad2d::synth;
  const auto sit = sy::generate_chain(4, 0, {sy::ActionId::SitDown}, 0);
  const auto stand = sy::generate_chain(4, 1, {sy::ActionId::StandUp}, 0);
  const auto down = oad2d::motion::compute_features(sit.joints);
  const auto up = oad2d::motion::compute_features(stand.joints);
  const auto c_down = oad2d::motion::vertical_course(down, 0, down.frames);
  const auto c_up = oad2d::motion::vertical_course(up, 0, up.frames);
  ASSERT_TRUE(lang::only_descends(c_down.drop_m, c_down.rise_m)) << c_down.drop_m << " " << c_down.rise_m;
  ASSERT_FALSE(lang::only_descends(c_up.drop_m, c_up.rise_m)) << c_up.drop_m << " " << c_up.rise_m;

  auto is_rising = [](const std::string& w) {
    const auto& r = lang::rising_lemmas();
    return std::find(r.begin(), r.end(), w) != r.end();
  };
  int contradicted = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const std::string dir = oad2d::test::save_rising_m2t(dir_->file("rising-" + std::to_string(seed)), seed);
    auto d = lang::Describer::load(dir, vq_);
    d.set_direction_guard(false);
    const auto free_down = d.describe(down, 0, 0).at(0), free_up = d.describe(up, 0, 0).at(0);
    d.set_direction_guard(true);
    const auto guarded_down = d.describe(down, 0, 0).at(0), guarded_up = d.describe(up, 0, 0).at(0);
    for (const auto& w : guarded_down.words) EXPECT_FALSE(is_rising(w)) << "seed " << seed << ": " << guarded_down.text;
    EXPECT_NEAR(guarded_down.drop_m, c_down.drop_m, 1e-6);
    EXPECT_EQ(guarded_up.words, free_up.words) << "seed " << seed;
    EXPECT_TRUE(guarded_up.excluded_words.empty());
    const bool rose = std::any_of(free_down.words.begin(), free_down.words.end(), is_rising);
    EXPECT_EQ(guarded_down.excluded_words.empty(), !rose) << "seed " << seed;
    if (rose) {
      ++contradicted;
      EXPECT_EQ(guarded_down.excluded_words, (std::vector<std::string>{"rise", "stand", "get", "jump"}));
    } else {
      EXPECT_EQ(guarded_down.words, free_down.words) << "seed " << seed;
    }
  }
  EXPECT_GE(contradicted, 3);  // the guard was put to work, not only left idle
}
