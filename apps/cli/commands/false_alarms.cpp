// proprio false-alarms: the detector's false-alarm rate by design, from the tail of its alarm
// scale on contact-free motion, fitted on some recordings and checked on others.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "proprio/core/error.h"
#include "proprio/core/parallel.h"
#include "proprio/core/recording.h"
#include "proprio/core/results.h"
#include "proprio/train/false_alarms.h"

namespace proprio::cli {
namespace fs = std::filesystem;
namespace {

struct FalseAlarmArgs {
  std::vector<std::string> fit, data;
  std::string robot;
  double block_s = 1.0;
  double skip_after_s = 0.3;
  bool json = false;
  CommonDetectOptions common;
};

// The alarm scales at which the fit's predicted block counts are checked against the observed.
constexpr double kLevels[] = {0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};

QuietRatios studyRecording(const FalseAlarmArgs& a, const std::string& dir) {
  const Recording rec = Recording::load(dir);
  if (!rec.meta.labelled)
    throw Error((fs::path(dir) / "meta.json").string() +
                ": not labelled; the false-alarm study needs to know when there is no contact");
  const RobotModel model = robotFor(dir, rec, a.robot);
  const OfflineOptions options = makeOptions(model, a.common, rec.meta.rate_hz);
  checkEstimatorInputs(dir, rec, options);
  warnIfModelMisfits(dir, rec, model, options.monitor);
  return quietRatios(model, rec, options, a.block_s, a.skip_after_s);
}

int runFalseAlarms(const FalseAlarmArgs& a) {
  std::vector<std::string> dirs = a.fit;
  dirs.insert(dirs.end(), a.data.begin(), a.data.end());
  std::vector<QuietRatios> studied(dirs.size());
  Progress progress("false alarms");
  parallelFor(dirs.size(), [&](size_t i) { studied[i] = studyRecording(a, dirs[i]); });
  progress.done();
  auto pooled = [&](size_t from, size_t to) {
    QuietRatios all;
    for (size_t i = from; i < to; ++i) {
      all.alarm_scales.insert(all.alarm_scales.end(), studied[i].alarm_scales.begin(),
                              studied[i].alarm_scales.end());
      all.hours += studied[i].hours;
      all.alarms += studied[i].alarms;
    }
    return all;
  };
  const QuietRatios fitted = pooled(0, a.fit.size());
  const QuietRatios checked = pooled(a.fit.size(), dirs.size());
  const RatioTail tail = fitRatioTail(fitted.alarm_scales, a.block_s);
  if (!(tail.scale > 0.0))
    throw Error("--fit: too few contact-free blocks of " + fmt("%g", a.block_s) + " s to fit (" +
                std::to_string(fitted.alarm_scales.size()) + ")");
  const RatioTail own = fitRatioTail(checked.alarm_scales, a.block_s);
  std::vector<ResultRow> rows;
  auto row = [&](const std::string& metric, double value, long n) {
    ResultRow r;
    r.task = "detection";
    r.method = a.common.estimator;
    r.metric = metric;
    r.value = value;
    r.n = n;
    rows.push_back(r);
  };
  const auto blocks = static_cast<long>(checked.alarm_scales.size());
  std::cerr << "false-alarms: fitted on " << tail.blocks << " blocks of " << fmt("%g", a.block_s)
            << " s (" << fmt("%.2f", fitted.hours)
            << " h): the alarm scale per block (the largest factor on the thresholds at which "
               "the detector would announce there) ~ Gumbel(mu "
            << fmt("%.3f", tail.location) << ", beta " << fmt("%.4f", tail.scale)
            << "); design false-alarm rate (a scale over 1): " << fmt("%.3g", tail.perHour(1.0))
            << " per hour\n"
            << "false-alarms: checked on " << blocks << " blocks (" << fmt("%.2f", checked.hours)
            << " h): " << checked.alarms << " false alarms; blocks over each scale, observed "
            << "(predicted by the fit):";
  for (const double level : kLevels) {
    long over = 0;
    for (const double m : checked.alarm_scales) over += m > level ? 1 : 0;
    const double predicted = tail.probabilityOver(level) * static_cast<double>(blocks);
    std::cerr << " " << fmt("%g", level) << ": " << over << " (" << fmt("%.1f", predicted) << ")";
    row("blocks_over_" + fmt("%g", level), static_cast<double>(over), blocks);
    row("blocks_over_" + fmt("%g", level) + "_predicted", predicted, blocks);
  }
  std::cerr << "\nfalse-alarms: the checked set's own fit: design rate "
            << fmt("%.3g", own.perHour(1.0)) << " per hour\n";
  row("design_false_alarms_per_hour", tail.perHour(1.0), tail.blocks);
  row("gumbel_location", tail.location, tail.blocks);
  row("gumbel_scale", tail.scale, tail.blocks);
  row("false_alarms", checked.alarms, blocks);
  row("hours", checked.hours, blocks);
  row("design_false_alarms_per_hour_checked_set", own.perHour(1.0), blocks);
  if (a.json) writeResults(std::cout, rows);
  return 0;
}

}  // namespace

void addFalseAlarms(CLI::App& app, Commands& commands) {
  auto fa = std::make_shared<FalseAlarmArgs>();
  auto* c = app.add_subcommand(
      "false-alarms",
      "The detector's false-alarm rate by design: per block of contact-free samples, the "
      "largest factor on the thresholds at which the detector would announce there (its "
      "minimum duration and evidence on max_i |tau_ext,i| / th_i), a Gumbel law fitted to it on "
      "the --fit recordings and its rate of a factor over 1 per hour; on the --data recordings "
      "the false alarms and the blocks over each factor against what the fit predicts. stderr: "
      "a summary; with --json, stdout: the results object.");
  c->add_option("--fit", fa->fit, "Labelled recordings the tail is fitted on")->required();
  c->add_option("--data", fa->data, "Labelled recordings it is checked on (held out)")->required();
  c->add_option("--robot", fa->robot, "Robot model overriding meta.json's");
  c->add_option("--block", fa->block_s, "Block length, s")->capture_default_str();
  c->add_option("--skip-after", fa->skip_after_s,
                "Seconds after each contact that are not counted (the estimate decays)")
      ->capture_default_str();
  c->add_flag("--json", fa->json, "stdout carries the results object");
  addDetectorOptions(c, fa->common);
  commands.push_back({c, [fa] { return runFalseAlarms(*fa); }});
}

}  // namespace proprio::cli
