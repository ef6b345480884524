#include <algorithm>
#include <fstream>
#include <iterator>
#include <sstream>

#include "commands.hpp"

namespace oad2d::cli {

std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> registry;  // function-local: safe from init-order issues
  return registry;
}

void add_all_commands(CLI::App& app) {
  auto entries = command_registry();
  std::sort(entries.begin(), entries.end(),
            [](const CommandEntry& a, const CommandEntry& b) { return a.key < b.key; });
  for (const auto& e : entries) e.add(app);
}

std::string typed_command_line() {
  std::ifstream f("/proc/self/cmdline", std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::stringstream ss(all);
  std::string out = "oad2d", a;
  for (bool first = true; std::getline(ss, a, '\0'); first = false)
    if (!first) out += " " + a;
  return out;
}

}  // namespace oad2d::cli
