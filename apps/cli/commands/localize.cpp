// proprio localize: contact link, point and force of each event.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "proprio/core/atomic_file.h"
#include "proprio/core/calibration.h"
#include "proprio/core/dynamics.h"
#include "proprio/core/error.h"
#include "proprio/core/offline.h"
#include "proprio/core/parallel.h"
#include "proprio/core/recording.h"
#include "proprio/core/results.h"
#include "proprio/core/robot_model.h"
#include "proprio/core/skeleton.h"
#include "proprio/localization/events_json.h"
#include "proprio/localization/localization.h"
#include "proprio/pipeline/analysis.h"
#include "proprio/train/calibration_fit.h"
#include "proprio/train/evaluation.h"
#include "proprio/train/paper.h"

#include <nlohmann/json.hpp>

#include "commands/localize.h"

namespace proprio::cli {
namespace {
using namespace localizing;  // NOLINT(google-build-using-namespace): this command's own parts

void addLocalizationRows(std::vector<ResultRow>& rows, LocalizationMethod method,
                         const LocalizationRun& run, const std::string& scenario, bool labelled) {
  auto add = [&](const char* task, const std::string& metric, double v, std::optional<double> paper,
                 long n) {
    rows.push_back({task, toString(method), metric, v, paper, scenario, n, ""});
  };
  // One row per link with errors: prefix + k + suffix, the link's RMSE over its events.
  auto add_by_link = [&](const std::string& prefix, const std::string& suffix,
                         const std::vector<double>& rmse,
                         const std::vector<std::vector<double>>& err2) {
    for (size_t k = 1; k < rmse.size() && k < err2.size(); ++k)
      if (!err2[k].empty())
        add("localization", prefix + std::to_string(k) + suffix, rmse[k], std::nullopt,
            static_cast<long>(err2[k].size()));
  };
  if (labelled) {
    add("localization", "link_accuracy", run.link_accuracy, std::nullopt, run.evaluated);
    add("localization", "link_accuracy_unambiguous",
        run.unambiguous_evaluated
            ? static_cast<double>(run.unambiguous_right) / run.unambiguous_evaluated
            : std::nan(""),
        std::nullopt, run.unambiguous_evaluated);
    add("localization", "rmse_point_cm", run.rmse_point_cm, std::nullopt, run.point_evaluated);
    add("localization", "link_log_loss", run.link_log_loss, std::nullopt,
        run.probability_evaluated);
    add("localization", "link_confidence_mean", run.link_confidence, std::nullopt,
        run.probability_evaluated);
    add("localization", "link_set_coverage", run.link_set_coverage, std::nullopt,
        run.probability_evaluated);
    add("localization", "link_set_mean_size", run.link_set_mean_size, std::nullopt,
        run.probability_evaluated);
    add("localization", "link_ece", run.link_ece, std::nullopt, run.probability_evaluated);
    add("localization", "rmse_l_cm", run.rmse_l_cm,
        method == LocalizationMethod::kPaper ? std::optional<double>(kPaperRmseCm) : std::nullopt,
        run.point_evaluated);
    add("localization", "force_rmse_n", run.force_rmse_n, std::nullopt, run.point_evaluated);
    if (run.spread_evaluated > 0)
      add("localization", "point_within_2sd", run.within_2sd_fraction, std::nullopt,
          run.spread_evaluated);
    const auto& c = run.rise_confusion;
    const long rise_n = c[0][0] + c[0][1] + c[1][0] + c[1][1];
    if (rise_n > 0) {
      add("classification", "hardness_by_rise_accuracy", run.rise_hardness_accuracy, std::nullopt,
          rise_n);
      add("classification", "hardness_by_rise_balanced", run.rise_hardness_balanced, std::nullopt,
          rise_n);
    }
    add("localization", "force_angle_deg_median", run.force_angle_deg_median, std::nullopt,
        run.point_evaluated);
    add_by_link("rmse_point_cm_link", "", run.rmse_point_cm_by_link, run.point_err2_by_link);
    add_by_link("rmse_point_cm_link", "_right_link", run.rmse_point_cm_by_link_right,
                run.point_err2_by_link_right);
    // The confusion matrix: events of true link k estimated as link m.
    for (size_t k = 1; k < run.confusion.size(); ++k)
      for (size_t m = 1; m < run.confusion[k].size(); ++m)
        if (run.confusion[k][m] > 0)
          add("localization", "link_confusion_true" + std::to_string(k) + "_as" + std::to_string(m),
              run.confusion[k][m], std::nullopt, run.evaluated);
    if (run.several_truth > 0) {
      add("localization", "several_reported_fraction", run.several_reported_fraction, std::nullopt,
          run.several_truth);
      add("localization", "several_links_accuracy", run.several_links_accuracy, std::nullopt,
          run.several_truth);
    }
    if (method == LocalizationMethod::kTrack && run.single_truth > 0)
      add("localization", "several_false_flag_rate", run.several_false_flag_rate, std::nullopt,
          run.single_truth);
    add_by_link("rmse_contact_point_cm_link", "", run.rmse_contact_point_cm_by_link,
                run.contact_point_err2_by_link);
    for (int j = 0; j < run.tau_error_rms.size(); ++j) {
      const std::string joint = std::to_string(j + 1);
      add("localization", "tau_error_rms_nm_joint" + joint, run.tau_error_rms[j], std::nullopt,
          run.point_evaluated);
      add("localization", "tau_contact_rms_nm_joint" + joint, run.tau_true_rms[j], std::nullopt,
          run.point_evaluated);
    }
  }
  if (!run.causal.empty() && labelled) {
    // The causal estimate 200 ms after each event's start.
    const LocalizationRun& c = run.causal.front();
    add("localization", "causal_200ms_link_accuracy", c.link_accuracy, std::nullopt, c.evaluated);
    add("localization", "causal_200ms_rmse_point_cm", c.rmse_point_cm, std::nullopt,
        c.point_evaluated);
    add_by_link("causal_200ms_rmse_point_cm_link", "", c.rmse_point_cm_by_link,
                c.point_err2_by_link);
  }
  add("localization", "ambiguous_fraction",
      run.estimated ? static_cast<double>(run.ambiguous) / run.estimated : std::nan(""),
      std::nullopt, run.estimated);
  add("timing", "us_per_estimate", run.us_median, std::nullopt, run.estimates_made);
  if (!run.us_sample.empty()) {
    const auto n = static_cast<long>(run.us_sample.size());
    add("timing", "us_per_sample_median", run.us_sample_median, std::nullopt, n);
    add("timing", "us_per_sample_p99", run.us_sample_p99, std::nullopt, n);
    add("timing", "us_per_sample_max", run.us_sample_max, std::nullopt, n);
  }
  add("timing", "us_per_estimate_p95", run.us_p95, std::nullopt, run.estimates_made);
  add("timing", "us_per_estimate_max", run.us_max, std::nullopt, run.estimates_made);
}

// For --calibrate-held-out: per recording, the calibration fitted on all the others (labelled
// contact-free samples, every trajectory fitted), as `proprio calibrate --holdout 0` would.
std::vector<Calibration> heldOutCalibrations(const LocalizeArgs& a) {
  if (a.data.size() < 2)
    throw Error("--calibrate-held-out: needs two or more --data recordings, got " +
                std::to_string(a.data.size()));
  if (!a.common.calibration.empty())
    throw Error("--calibrate-held-out: fits its own calibrations; drop --calibration " +
                a.common.calibration);
  requireOneRobot(a.data, a.robot);
  const Recording first = Recording::load(a.data.front());
  const RobotModel model = robotFor(a.data.front(), first, a.robot);
  const OfflineOptions options = makeOptions(model, a.common, first.meta.rate_hz);
  CalibrationOptions co;
  co.holdout_share = 0.0;
  std::vector<Calibration> out;
  for (size_t i = 0; i < a.data.size(); ++i) {
    std::vector<std::string> others;
    for (size_t k = 0; k < a.data.size(); ++k)
      if (k != i) others.push_back(a.data[k]);
    std::cerr << "localize: calibrating without " << a.data[i] << " (" << i + 1 << "/"
              << a.data.size() << ")\n";
    out.push_back(fitCalibration(model, others, options, co));
  }
  return out;
}

using CalibrationFor = std::function<const Calibration*(size_t)>;

// Every recording of --data localized: one at a time with a progress bar, or several on both
// cores, one recording each (timing figures then share the machine, as they would beside a
// control loop); `report`: each one's summary on stderr as it finishes.
std::vector<LocalizedRecording> localizeAll(const LocalizeArgs& a,
                                            const CalibrationFor& calibration_for, bool report) {
  std::vector<LocalizedRecording> done(a.data.size());
  if (a.data.size() == 1) {
    done[0] = localizeRecording(a, a.data[0], report, false, calibration_for(0));
    if (report) std::cerr << done[0].summary;
    return done;
  }
  std::mutex io;
  size_t finished = 0;
  parallelFor(a.data.size(), [&](size_t i) {
    done[i] = localizeRecording(a, a.data[i], false, true, calibration_for(i));
    if (!report) return;
    std::lock_guard<std::mutex> lock(io);
    std::cerr << done[i].summary << "localize: " << ++finished << "/" << a.data.size()
              << " recordings\n";
  });
  return done;
}

// For --relative-noise-held-out: each recording localized with the relative noise that, of the
// candidates, does best by the link (bestByLink) on the other recordings' events. With
// --calibrate-held-out the others are scored with the same calibration as the recording (fitted
// without it), so that nothing of the recording enters the choice. Each recording is detected
// once per calibration (the relative noise changes only the localization), and localized with
// every candidate before the next is detected: two recordings in memory at a time, as without
// the option.
std::vector<LocalizedRecording> localizeWithHeldOutNoise(const LocalizeArgs& a,
                                                         const std::vector<Calibration>& held_out) {
  const size_t n = a.data.size();
  const std::vector<double>& grid = a.relative_noise_held_out;
  if (n < 2)
    throw Error("--relative-noise-held-out: needs two or more --data recordings, got " +
                std::to_string(n));
  const size_t folds = held_out.empty() ? 1 : n;
  // passes[f][c][r]: recording r localized with candidate c and fold f's calibration.
  std::vector<std::vector<std::vector<LocalizedRecording>>> passes(folds);
  std::mutex io;
  size_t finished = 0;
  for (size_t f = 0; f < folds; ++f) {
    std::cerr << "localize: " << n << " recordings with " << grid.size() << " relative noises"
              << (held_out.empty() ? "" : " (calibration without " + a.data[f] + ")") << "\n";
    passes[f].assign(grid.size(), std::vector<LocalizedRecording>(n));
    parallelFor(n, [&](size_t r) {
      const DetectedRecording d =
          detectRecording(a, a.data[r], false, held_out.empty() ? nullptr : &held_out[f],
                          "--relative-noise-held-out");
      for (size_t c = 0; c < grid.size(); ++c)
        passes[f][c][r] = localizeDetected(a, d, false, true, grid[c]);
      std::lock_guard<std::mutex> lock(io);
      std::cerr << "localize: " << ++finished << "/" << folds * n << " recordings\n";
    });
  }
  std::vector<LocalizedRecording> out(n);
  for (size_t i = 0; i < n; ++i) {
    const auto& pass = passes[held_out.empty() ? 0 : i];
    std::vector<LocalizationRun> candidates;
    for (size_t c = 0; c < grid.size(); ++c) {
      std::vector<LocalizationRun> others;
      for (size_t r = 0; r < n; ++r)
        if (r != i) others.push_back(pass[c][r].runs.front());
      candidates.push_back(combineRuns(others));
    }
    const size_t best = bestByLink(candidates);
    out[i] = pass[best][i];
    std::ostringstream line;
    line << "localize: " << a.data[i] << ": relative noise " << grid[best]
         << " chosen on the other recordings (link right for";
    for (size_t c = 0; c < grid.size(); ++c)
      line << (c ? "," : "") << " " << candidates[c].link_right << " at " << grid[c];
    line << " of " << candidates[best].evaluated << ")\n";
    out[i].summary = line.str() + out[i].summary;
    std::cerr << out[i].summary;
  }
  return out;
}

int runLocalize(const LocalizeArgs& a) {
  if (a.causal_noise && (a.method == "event" || a.method == "track" || a.method == "all"))
    throw Error(
        "--causal-noise: the streaming pipeline localizes with the surface or the paper "
        "method, not --method " +
        a.method);
  {
    std::vector<std::string> inputs = a.data;
    inputs.push_back(a.common.calibration);
    refuseInputAsOutput("--events", a.events_file, inputs);
  }
  const std::vector<Calibration> held_out =
      a.calibrate_held_out ? heldOutCalibrations(a) : std::vector<Calibration>{};
  const bool several = a.data.size() > 1;
  const std::vector<LocalizedRecording> done =
      a.relative_noise_held_out.empty()
          ? localizeAll(
                a, [&](size_t i) { return held_out.empty() ? nullptr : &held_out[i]; }, true)
          : localizeWithHeldOutNoise(a, held_out);
  // Results per scenario (the recordings of one scenario combined), in the order first seen;
  // with several scenarios, all of them combined too (scenario "all").
  const std::vector<LocalizationMethod> methods = localizeMethods(a.method);
  std::vector<std::string> scenarios;
  for (const auto& d : done)
    if (std::find(scenarios.begin(), scenarios.end(), d.scenario) == scenarios.end())
      scenarios.push_back(d.scenario);
  if (scenarios.size() > 1) scenarios.push_back("all");
  std::vector<ResultRow> rows;
  for (const std::string& scenario : scenarios) {
    bool labelled = true;
    for (size_t mi = 0; mi < methods.size(); ++mi) {
      std::vector<LocalizationRun> runs;
      for (const auto& d : done)
        if (scenario == "all" || d.scenario == scenario) {
          runs.push_back(d.runs[mi]);
          labelled = labelled && d.labelled;
        }
      const LocalizationRun run = runs.size() == 1 ? runs.front() : combineRuns(runs);
      addLocalizationRows(rows, methods[mi], run, scenario, labelled);
      if (several)
        std::cerr << "localize, " << scenario << " (" << runs.size()
                  << " recordings): " << runSummaryLine(methods[mi], run, labelled).substr(9);
    }
  }
  std::string lines;
  for (const auto& d : done) lines += d.lines;
  if (!a.events_file.empty()) writeFileAtomically(a.events_file, lines);
  if (a.json)
    writeResults(std::cout, rows);
  else
    std::cout << lines;
  return 0;
}

// The surface method's options (LocalizerOptions): the force model, the link choice and the
// noise it is made in.
void addLocalizerOptions(CLI::App* c, LocalizeArgs& a) {
  c->add_option("--relative-noise", a.relative_noise,
                "Surface method: an error of tau_ext in proportion to each joint's torque "
                "(0.1 = 10 %), added to the joint noise for the link choice and the point")
      ->capture_default_str();
  c->add_option("--link-temperature", a.link_temperature,
                "Surface and event methods: the temperature T of the link probabilities, "
                "exp(-(chi^2_k - chi^2_min) / 2T) (the events' link_probabilities)")
      ->capture_default_str();
  c->add_option("--link-set-mass", a.link_set_mass,
                "Surface and event methods: the mass of the link probabilities each event's "
                "link_set holds (calibrated so that the set holds the touched link in 0.9 of "
                "the contacts)")
      ->capture_default_str();
  c->add_option("--force-scale", a.force_scale,
                "Surface and event methods: a Gaussian prior on the contact force, its scale in "
                "N (a point whose torques need an implausible force fits worse; 0: none)")
      ->capture_default_str();
  c->add_option("--tangential-penalty", a.tangential_penalty,
                "With --friction: penalty on the tangential force, relative to the Jacobian's "
                "scale (0: none)")
      ->capture_default_str();
  c->add_option("--distal-floor", a.distal_floor_nm,
                "Surface and event methods: the most distal joint with |tau_ext| above this "
                "(N*m) bounds the contact's link from below")
      ->capture_default_str();
  c->add_option("--link-tolerance", a.link_tolerance,
                "Surface method: choose the most proximal link whose best fit's chi^2 (in "
                "units of --joint-noise) is within this of the best fit's (0: the best fit)")
      ->capture_default_str();
  c->add_option("--posterior-temperature", a.posterior_temperature,
                "Surface method: report the mean of the chosen link's candidate points "
                "weighted by exp(-(chi^2 - chi^2_min) / 2T), moved onto the surface (where "
                "several points fit, their middle is nearer on average; 0: the best fit)")
      ->capture_default_str();
  c->add_option("--min-joint-noise", a.min_joint_noise,
                "Surface method: no joint's noise below this, N*m, however it was measured "
                "(0: none)")
      ->capture_default_str();
  c->add_option("--joint-noise", a.joint_noise,
                "Surface method: per joint noise of tau_ext, N*m, comma-separated, for "
                "--link-tolerance (default: --distal-floor / 2 for every joint)")
      ->delimiter(',');
  c->add_option("--friction", a.friction,
                "Surface method: friction coefficient of the force cone (0: normal force)")
      ->capture_default_str();
}

// The track method's own options (the contact tracker and several contacts).
void addTrackOptions(CLI::App* c_loc, LocalizeArgs& a) {
  c_loc
      ->add_option("--track-temperature", a.track_temperature,
                   "Track method: the temperature T of the contact tracker's posterior, "
                   "exp(-(chi^2 - chi^2_min) / 2T) over the contact, once the contact is long")
      ->capture_default_str();
  c_loc
      ->add_option("--track-temperature-rate", a.track_temperature_rate,
                   "Track method: T grows by this per independent sample scored, from 1 to "
                   "--track-temperature (0: --track-temperature from the first block)")
      ->capture_default_str();
  c_loc
      ->add_option("--track-set-mass", a.track_set_mass,
                   "Track method: the mass of the link probabilities each event's link_set holds "
                   "(calibrated so that the set holds the touched link in 0.9 of the contacts)")
      ->capture_default_str();
  c_loc
      ->add_option("--track-friction", a.track_friction,
                   "Track method: friction coefficient of the cone each block's mean force lies in")
      ->capture_default_str();
  c_loc
      ->add_option("--track-occam", a.track_occam,
                   "Track method: report the most proximal link whose probability is within "
                   "this many nats of the most probable one's (0: the most probable)")
      ->capture_default_str();
  c_loc
      ->add_option("--max-contacts", a.max_contacts,
                   "Track method: the most contacts an event is reported with (2: a second "
                   "contact is reported where one contact does not explain the torques' history; "
                   "1: always one)")
      ->capture_default_str();
  c_loc
      ->add_option("--several-rate", a.several_rate,
                   "Track method: report a second contact when, after the change point of the "
                   "one-contact fit's chi^2 growth, it grows by more than this per degree of "
                   "freedom (1: as the noise model expects)")
      ->capture_default_str();
}

}  // namespace

void addLocalize(CLI::App& app, Commands& commands) {
  auto loc = std::make_shared<LocalizeArgs>();
  auto* c_loc = app.add_subcommand(
      "localize",
      "Detect every contact of one or more recordings and estimate where and how hard it hit, "
      "as the streaming pipeline does (each event's final estimate, at its torque peak), with "
      "the whole recording's quiet tau_ext noise. stdout: the events as JSON Lines with point, "
      "force, s and "
      "link; with --json, the results object (point and force errors, link accuracy, time per "
      "estimate; per scenario with several recordings); stderr: a summary.");
  c_loc
      ->add_option("--data", loc->data,
                   "Recording directories; with several, the results per scenario (their "
                   "recordings combined) and over all, and each event tagged with its recording")
      ->required();
  c_loc->add_option("--robot", loc->robot, "Robot model overriding meta.json's");
  c_loc
      ->add_option("--method", loc->method,
                   "surface (proprio's: the collision surface, the force solved in closed form), "
                   "track (the contact tracker: a posterior over the surface from every sample "
                   "of the contact), event (surface, fitted over up to 9 samples of each event), "
                   "paper (the skeleton line, DIRECT-L + BOBYQA), both (surface and paper) or all "
                   "(events on stdout from the first)")
      ->check(CLI::IsMember({"paper", "surface", "track", "event", "both", "all"}))
      ->capture_default_str();
  c_loc->add_option("--events", loc->events_file, "Also write the events to this file");
  c_loc->add_flag("--json", loc->json, "stdout carries only the results object");
  c_loc
      ->add_option("--average", loc->average_ms,
                   "Estimate from the mean tau_ext over +-this many ms around the torque peak "
                   "(0: the peak sample alone)")
      ->capture_default_str();
  c_loc
      ->add_option("--baseline", loc->baseline_ms,
                   "Subtract from each event's tau_ext its mean over this many ms before the "
                   "event (the pose's offset: the model's error, not the contact's torque; 0: "
                   "none); the noise per joint is then measured on tau_ext minus that baseline")
      ->capture_default_str();
  c_loc
      ->add_option("--baseline-gap", loc->baseline_gap_ms,
                   "The --baseline window ends this many ms before the event's first sample "
                   "over threshold (the contact's rise comes before it)")
      ->capture_default_str();
  c_loc
      ->add_option("--rise-window", loc->rise_window_ms,
                   "Each event's rise (rise_s) goes to its running torque peak's first plateau "
                   "(30 ms without 10 % more), or to its peak this many ms after its first "
                   "sample over threshold if sooner")
      ->capture_default_str();
  c_loc
      ->add_option("--hard-rise", loc->hard_rise_ms,
                   "Hard/soft by the rise, each event's hardness (hardness_from: rise) and its "
                   "score against the labels: hard when an event's rise is under this many ms "
                   "(the simulator's force pushes: 40)")
      ->capture_default_str();
  addLocalizerOptions(c_loc, *loc);
  c_loc->add_flag("--oracle-torque", loc->oracle_torque,
                  "Diagnostic: detect as usual, but localize from the exact joint torque of the "
                  "labelled contact, J(p)^T F, noise- and model-error-free: what the torques can "
                  "tell at all");
  c_loc->add_flag("--calibrate-held-out", loc->calibrate_held_out,
                  "With several recordings: localize each with a model-error calibration fitted "
                  "on all the others (leave one recording out; as proprio calibrate --holdout "
                  "0), so that no recording is scored with a correction fitted on it");
  c_loc
      ->add_option("--relative-noise-held-out", loc->relative_noise_held_out,
                   "With several labelled recordings: localize each with the --relative-noise, "
                   "of these (comma-separated), that gives the most right links (of the first "
                   "--method) on all the "
                   "others (ties: the lower log loss of the true link, then the first listed), "
                   "so that no recording is scored with a value chosen on it (leave one "
                   "recording out; with --calibrate-held-out, the others scored with the "
                   "recording's own held-out calibration)")
      ->delimiter(',')
      ->excludes("--relative-noise");
  addTrackOptions(c_loc, *loc);
  c_loc->add_flag("--track", loc->track,
                  "Surface method: also estimate every sample of each contact, warm-started "
                  "(for the time per estimate while a contact lasts)");
  c_loc->add_flag("--batch", loc->batch,
                  "Surface and paper methods: localize each event over its recorded samples, at "
                  "its torque peak found after its end (as the event and track methods, "
                  "--oracle-torque and --track do), in place of the streaming pipeline that the "
                  "ROS nodes and the closed loop run");
  c_loc
      ->add_flag("--causal-noise", loc->causal_noise,
                 "Surface and paper methods: the streaming pipeline measures the tau_ext noise "
                 "on the quiet samples so far, as a live front end does, in place of the whole "
                 "recording's quiet RMS")
      ->excludes("--batch")
      ->excludes("--oracle-torque")
      ->excludes("--track");
  addDetectorOptions(c_loc, loc->common);
  commands.push_back({c_loc, [loc] { return runLocalize(*loc); }});
}

}  // namespace proprio::cli
