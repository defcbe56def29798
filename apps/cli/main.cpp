// proprio: collision information from the joint torque sensors of a robot arm.
#include <CLI/CLI.hpp>
#include <iostream>

#include "commands.h"
#include "option_ranges.h"
#include "proprio/core/error.h"

int main(int argc, char** argv) {
  CLI::App app{
      "proprio: turns the joint torque sensors of a robot arm into collision information "
      "(detection, link, duration class).\nRecordings, events and results follow the formats "
      "in docs/guide/formats.md."};
  app.require_subcommand(1);

  proprio::cli::Commands commands;
  proprio::cli::addDetect(app, commands);
  proprio::cli::addLocalize(app, commands);
  proprio::cli::addTrain(app, commands);
  proprio::cli::addEvaluate(app, commands);
  proprio::cli::addThresholds(app, commands);
  proprio::cli::addFalseAlarms(app, commands);
  proprio::cli::addCalibrate(app, commands);
  proprio::cli::addDemo(app, commands);
  proprio::cli::addReactEval(app, commands);
  proprio::cli::addReport(app, commands);
  proprio::cli::addSynth(app, commands);
  proprio::cli::addSimulate(app, commands);
  proprio::cli::addValidate(app, commands);
  proprio::cli::addSummary(app, commands);
  proprio::cli::addInfo(app, commands);
  proprio::cli::addImportBag(app, commands);
  proprio::cli::addExportBag(app, commands);

  proprio::cli::addRangeChecks(app);
  CLI11_PARSE(app, argc, argv);
  try {
    for (const proprio::cli::Command& c : commands)
      if (*c.sub) return c.run();
  } catch (const proprio::Error& e) {
    std::cerr << "proprio: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "proprio: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
