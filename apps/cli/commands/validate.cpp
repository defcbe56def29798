// proprio validate: checks recordings against the format.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "proprio/core/recording.h"
#include "proprio/core/validate.h"

namespace proprio::cli {
namespace {

int runValidate(const std::vector<std::string>& dirs) {
  bool all_valid = true;
  for (const std::string& dir : dirs) {
    const ValidationReport r = validateRecording(dir);
    if (r.violations.empty()) {
      std::cout << dir << ": valid (" << r.samples << " samples, " << r.events << " events)\n";
      continue;
    }
    all_valid = false;
    std::cout << dir << ": " << r.violations.size() << (r.truncated ? "+" : "") << " violations\n";
    for (const auto& v : r.violations) std::cout << "  " << v << "\n";
  }
  return all_valid ? 0 : 1;
}

}  // namespace

void addValidate(CLI::App& app, Commands& commands) {
  auto validate_dirs = std::make_shared<std::vector<std::string>>();
  auto* c_val = app.add_subcommand(
      "validate", "Check recordings against the recording format; lists every violation found.");
  c_val->add_option("dirs", *validate_dirs, "Recording directories")->required();
  commands.push_back({c_val, [validate_dirs] { return runValidate(*validate_dirs); }});
}

}  // namespace proprio::cli
