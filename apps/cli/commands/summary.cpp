// proprio summary: what a set of recordings holds.
#include <algorithm>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "proprio/core/recording.h"

namespace proprio::cli {
namespace {

int runSummary(const std::vector<std::string>& dirs) {
  // Recordings of one scenario add up into one row.
  std::map<std::string, RecordingSummary> rows;
  std::vector<std::string> order;
  int joints = 0;
  for (const std::string& dir : dirs) {
    const RecordingSummary s = summarize(loadWithProgress(dir));
    joints = std::max(joints, static_cast<int>(s.events_per_link.size()) - 1);
    auto [it, inserted] = rows.try_emplace(s.scenario, s);
    if (inserted) {
      order.push_back(s.scenario);
      continue;
    }
    RecordingSummary& r = it->second;
    const bool had = r.events > 0, has = s.events > 0;
    r.minutes += s.minutes;
    r.samples += s.samples;
    r.trajectories += s.trajectories;
    r.force_median_n =
        r.events + s.events > 0
            ? (r.force_median_n * r.events + s.force_median_n * s.events) / (r.events + s.events)
            : 0.0;  // event-weighted mean of the recordings' medians
    r.events += s.events;
    r.single += s.single;
    r.continuous += s.continuous;
    r.events_per_link.resize(std::max(r.events_per_link.size(), s.events_per_link.size()), 0);
    for (size_t k = 0; k < s.events_per_link.size(); ++k)
      r.events_per_link[k] += s.events_per_link[k];
    if (has) {
      r.force_min_n = had ? std::min(r.force_min_n, s.force_min_n) : s.force_min_n;
      r.force_max_n = had ? std::max(r.force_max_n, s.force_max_n) : s.force_max_n;
    }
    for (const auto& [k, v] : s.hardness) r.hardness[k] += v;
    for (const auto& [k, v] : s.motion) r.motion[k] += v;
    for (const auto& [k, v] : s.intent) r.intent[k] += v;
  }
  std::cout << "| scenario | minutes | trajectories | events | per link 1.." << joints
            << " | peak force min / median / max (N) | single / continuous | labels |\n";
  std::cout << "|---|---|---|---|---|---|---|---|\n";
  RecordingSummary total;
  total.events_per_link.assign(static_cast<size_t>(joints + 1), 0);
  for (const std::string& name : order) {
    const RecordingSummary& r = rows[name];
    std::string per_link, labels;
    for (size_t k = 1; k < r.events_per_link.size(); ++k) {
      per_link += (k > 1 ? " " : "") + std::to_string(r.events_per_link[k]);
      total.events_per_link[k] += r.events_per_link[k];
    }
    for (const auto* m : {&r.hardness, &r.motion, &r.intent})
      for (const auto& [k, v] : *m)
        labels += (labels.empty() ? "" : ", ") + k + " " + std::to_string(v);
    std::cout << "| " << name << " | " << fmt("%.1f", r.minutes) << " | " << r.trajectories << " | "
              << r.events << " | " << per_link << " | "
              << (r.events ? fmt("%.0f", r.force_min_n) + " / " + fmt("%.0f", r.force_median_n) +
                                 " / " + fmt("%.0f", r.force_max_n)
                           : std::string("-"))
              << " | " << r.single << " / " << r.continuous << " | " << labels << " |\n";
    total.minutes += r.minutes;
    total.trajectories += r.trajectories;
    total.events += r.events;
    total.single += r.single;
    total.continuous += r.continuous;
  }
  std::string per_link;
  for (size_t k = 1; k < total.events_per_link.size(); ++k)
    per_link += (k > 1 ? " " : "") + std::to_string(total.events_per_link[k]);
  std::cout << "| all | " << fmt("%.1f", total.minutes) << " | " << total.trajectories << " | "
            << total.events << " | " << per_link << " | | " << total.single << " / "
            << total.continuous << " | |\n";
  return 0;
}

}  // namespace

void addSummary(CLI::App& app, Commands& commands) {
  auto summary_dirs = std::make_shared<std::vector<std::string>>();
  auto* c_sum = app.add_subcommand(
      "summary",
      "Per-scenario table of labelled recordings: minutes, trajectories, events, events per link, "
      "peak-force range, single/continuous and label counts.");
  c_sum->add_option("dirs", *summary_dirs, "Recording directories")->required();
  commands.push_back({c_sum, [summary_dirs] { return runSummary(*summary_dirs); }});
}

}  // namespace proprio::cli
