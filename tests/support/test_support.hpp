#pragma once
// Helpers shared by the test suites: where the reference fixtures are, scratch folders,
// running the real CLI and the reference Python (numpy / scikit-learn).
#include <string>
#include <vector>

namespace oad2d::test {

// The project's source tree (compiled in; OAD2D_SOURCE_DIR overrides).
std::string source_dir();

// ../shared/fixtures/<sub> relative to the source tree, or "" when absent. Tests that need it
// call OAD2D_REQUIRE_FIXTURES(sub) which GTEST_SKIPs with a message.
std::string fixtures_dir(const std::string& sub = "");
#define OAD2D_REQUIRE_FIXTURES(dirvar, sub)                                            \
  const std::string dirvar = ::oad2d::test::fixtures_dir(sub);                          \
  if (dirvar.empty()) GTEST_SKIP() << "../shared/fixtures/" << (sub) << " not present"

// Fresh empty folder under the system temp dir, removed by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs argv (no shell), capturing stdout and stderr, optionally feeding stdin.
CommandResult run_command(const std::vector<std::string>& argv, const std::string& stdin_data = "");

// The built `oad2d` CLI (OAD2D_CLI from CTest); "" if unknown.
std::string cli_path();
CommandResult run_cli(const std::vector<std::string>& args);

// A tiny synthetic corpus (`synth-motion --clips N --seed S` into `data`) and a tiny VQ-VAE
// trained on it for one epoch into `vqvae` (codebook 32): the fixture of the describer,
// M2T and detector CLI tests. Returns the first failing command's result (exit_code ≠ 0), or
// the VQ-VAE run's.
CommandResult make_tiny_corpus_and_vqvae(const std::string& data, const std::string& vqvae, int clips, int seed);

// Python with numpy (OAD2D_PYTHON from CMake), or "" → tests skip via OAD2D_REQUIRE_PYTHON.
std::string python_path();
bool python_has_module(const std::string& module);
#define OAD2D_REQUIRE_PYTHON(module)                                                   \
  if (!::oad2d::test::python_has_module(module))                                       \
  GTEST_SKIP() << "python3 with " << (module) << " not available"
// Runs `python -c code args...`.
CommandResult run_python(const std::string& code, const std::vector<std::string>& args = {});

void write_text(const std::string& path, const std::string& text);
std::string read_text(const std::string& path);

}  // namespace oad2d::test
