// proprio report: one self-contained HTML page of recordings and their events.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "proprio/core/atomic_file.h"
#include "proprio/core/error.h"
#include "proprio/core/offline.h"
#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"
#include "proprio/train/report.h"

namespace proprio::cli {
namespace {

struct ReportArgs {
  std::vector<std::string> data;
  std::string robot;
  std::string events_file;
  std::string models_dir;  // "": the robot's shipped set; "none": no classes
  std::string out;
  std::string title = "proprio report";
  int max_points = 4000;
  std::string method = "surface";
  CommonDetectOptions common;
};

int runReport(const ReportArgs& a) {
  std::vector<std::string> inputs = a.data;
  inputs.push_back(a.events_file);
  inputs.push_back(a.common.calibration);
  refuseInputAsOutput("--out", a.out, inputs);
  std::vector<Recording> recs;
  recs.reserve(a.data.size());
  std::vector<ReportRecording> parts;
  ReportOptions ro;
  for (const std::string& dir : a.data) {
    recs.push_back(loadWithProgress(dir));
    RobotModel model = robotFor(dir, recs.back(), a.robot);
    const OfflineOptions o = makeOptions(model, a.common, recs.back().meta.rate_hz);
    if (parts.empty()) ro.offline = o;
    if (!parts.empty() && model.name() != parts.front().model.name())
      throw Error(dir + ": robot '" + model.name() + "', the first recording's is '" +
                  parts.front().model.name() + "' (one robot per report)");
    parts.push_back({dir, &recs.back(), model});
  }
  ro.events_file = a.events_file;
  ro.models_dir = a.models_dir;
  ro.max_points = a.max_points;
  ro.title = a.title;
  ro.method = a.method == "track" ? LocalizationMethod::kTrack : LocalizationMethod::kSurface;
  writeReport(a.out, parts, ro, std::cerr);
  return 0;
}

}  // namespace

void addReport(CLI::App& app, Commands& commands) {
  auto report = std::make_shared<ReportArgs>();
  auto* c_report = app.add_subcommand(
      "report",
      "Write one self-contained HTML file (opens offline) about one or more recordings: per "
      "recording tau_ext per joint with its thresholds, the detected events and the ground truth "
      "(zoom, pan); per event link, point and force on a 3-D view of the arm at its torque peak, "
      "its classes and alternatives; summary tables beside the paper's figures.");
  c_report->add_option("--data", report->data, "Recording directories")->required();
  c_report->add_option("--out", report->out, "The HTML file to write")->required();
  c_report->add_option("--robot", report->robot,
                       "Robot model overriding meta.json's: built-in name or .xml/.urdf path");
  c_report->add_option("--events", report->events_file,
                       "Show these events (JSON Lines, e.g. from localize or the ROS node) "
                       "instead of detecting");
  c_report->add_option("--models", report->models_dir,
                       "Learned model set for the events' classes (default: the robot's shipped "
                       "set; none: no classes)");
  c_report->add_option("--title", report->title, "The page's title")->capture_default_str();
  c_report
      ->add_option("--method", report->method,
                   "Localization of the events it detects: surface, or track (the contact "
                   "tracker, which also reports two contacts at once; every contact is drawn)")
      ->check(CLI::IsMember({"surface", "track"}))
      ->capture_default_str();
  c_report
      ->add_option("--max-points", report->max_points,
                   "Per recording and joint, about this many points of tau_ext (min/max "
                   "of each stretch)")
      ->capture_default_str();
  addDetectorOptions(c_report, report->common);
  commands.push_back({c_report, [report] { return runReport(*report); }});
}

}  // namespace proprio::cli
