// The CLI is a table of subcommands. Each one lives in its own file and adds
// itself to the CLI11 app; `run` is called when its subcommand was given.
// Errors propagate as exceptions to main(), which turns them into one message
// and one exit code.
#ifndef SWIMFIT_CLI_COMMANDS_HPP_
#define SWIMFIT_CLI_COMMANDS_HPP_

#include <functional>
#include <memory>
#include <vector>

#include <CLI/CLI.hpp>

namespace swimfit::cli {

struct Command {
  CLI::App* app = nullptr;    // the subcommand
  std::function<int()> run;   // its action; returns the exit code
};

// Each Add* registers one subcommand on `app`. Options are bound to state the
// returned Command's `run` owns.
Command AddFitCommand(CLI::App& app);
Command AddCheckCommand(CLI::App& app);

}  // namespace swimfit::cli

#endif  // SWIMFIT_CLI_COMMANDS_HPP_
