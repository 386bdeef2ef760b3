// The CLI is a table of subcommands. Each one lives in its own file and adds
// itself to the CLI11 app; `run` is called when its subcommand was given.
// Errors propagate as exceptions to main(), which turns them into one message
// and one exit code.
#ifndef SWIMFIT_CLI_COMMANDS_HPP_
#define SWIMFIT_CLI_COMMANDS_HPP_

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace swimfit {
struct FitResult;
class OutputSet;
struct RenderOptions;
}  // namespace swimfit

namespace swimfit::cli {

struct Command {
  CLI::App* app = nullptr;   // the subcommand
  std::function<int()> run;  // its action; returns the exit code
};

// Each Add* registers one subcommand on `app`. Options are bound to state the
// returned Command's `run` owns.
Command AddFitCommand(CLI::App& app);
Command AddCheckCommand(CLI::App& app);
Command AddPlotCommand(CLI::App& app);        // plot_command.cpp
Command AddPlanCommand(CLI::App& app);        // plan_command.cpp
Command AddSimulateCommand(CLI::App& app);    // simulate_command.cpp
Command AddBatchCommand(CLI::App& app);       // batch_command.cpp
Command AddSynthesizeCommand(CLI::App& app);  // batch_command.cpp
Command AddPredictCommand(CLI::App& app);     // predict_command.cpp
Command AddVerifyCommand(CLI::App& app);      // verify_command.cpp
Command AddSplitsCommand(CLI::App& app);      // splits_command.cpp
Command AddReportCommand(CLI::App& app);      // report_command.cpp

// Renders every figure of a fit into `dir` as part of `outputs`
// (plot_command.cpp), for `fit --plots`.
void StageFitPlots(const FitResult& result, const std::string& dir, OutputSet& outputs,
                   const RenderOptions& render);

}  // namespace swimfit::cli

#endif  // SWIMFIT_CLI_COMMANDS_HPP_
