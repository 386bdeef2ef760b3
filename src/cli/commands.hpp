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
struct ModelParameters;
struct Pool;
class OutputSet;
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
void StageFitPlots(const FitResult& result, const std::string& dir, OutputSet& outputs);
// Renders the plan and pacing-comparison figures of one race into `dir` as
// part of `outputs`, for `plan --plots`. `label` names the model's source in
// the titles.
void StagePlanPlots(const ModelParameters& model, const std::string& label, double distance_m,
                    const Pool& pool, const std::string& dir, OutputSet& outputs);

}  // namespace swimfit::cli

#endif  // SWIMFIT_CLI_COMMANDS_HPP_
