// The CLI's commands: each in its own file under commands/ with its options, registered on the
// application by its add function (main.cpp calls them in the order of `proprio --help`).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

namespace proprio::cli {

// A subcommand and what runs it once parsed (its options live with the closure).
struct Command {
  CLI::App* sub;
  std::function<int()> run;
};

using Commands = std::vector<Command>;

void addDetect(CLI::App& app, Commands& commands);
void addLocalize(CLI::App& app, Commands& commands);
void addTrain(CLI::App& app, Commands& commands);
void addEvaluate(CLI::App& app, Commands& commands);
void addThresholds(CLI::App& app, Commands& commands);
void addFalseAlarms(CLI::App& app, Commands& commands);
void addCalibrate(CLI::App& app, Commands& commands);
void addDemo(CLI::App& app, Commands& commands);
void addReactEval(CLI::App& app, Commands& commands);
void addReport(CLI::App& app, Commands& commands);
void addSynth(CLI::App& app, Commands& commands);
void addSimulate(CLI::App& app, Commands& commands);
void addValidate(CLI::App& app, Commands& commands);
void addSummary(CLI::App& app, Commands& commands);
void addInfo(CLI::App& app, Commands& commands);
void addImportBag(CLI::App& app, Commands& commands);
void addExportBag(CLI::App& app, Commands& commands);

}  // namespace proprio::cli
