#pragma once
// One command-line parse for crosscut, crosscut-server and crosscut-worker, so that bad
// usage exits with one documented code (kExitUsage) everywhere instead of CLI11's own
// (105 to 114), and an unknown flag gets a did-you-mean as spec keys do.
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "dem/model_spec.h"

namespace crosscut {

// Exit codes of every crosscut program (README, "Exit codes"): 0 done; 1 the work ran and
// failed (a job, a check, a connection); 2 bad usage or bad input, nothing was run; 3 a
// watched sweep was cancelled (none failed).
inline constexpr int kExitUsage = 2;

namespace cli_detail {

// The deepest subcommand the command line selected: the one whose flags apply.
inline const CLI::App* SelectedCommand(const CLI::App& app) {
  for (const CLI::App* sub : app.get_subcommands()) {
    if (sub->parsed()) return SelectedCommand(*sub);
  }
  return &app;
}

inline std::string DidYouMean(const CLI::App& app, const std::vector<std::string>& extras) {
  const CLI::App* command = SelectedCommand(app);
  std::vector<std::string> flags;
  for (const CLI::Option* opt : command->get_options()) {
    for (const std::string& name : opt->get_lnames()) flags.push_back("--" + name);
  }
  for (const CLI::App* sub : command->get_subcommands({})) flags.push_back(sub->get_name());
  for (const std::string& extra : extras) {
    const std::string flag = extra.substr(0, extra.find('='));
    const std::string closest = dem::ClosestName(flag, flags);
    if (!closest.empty()) return "; did you mean '" + closest + "'?";
  }
  return "";
}

}  // namespace cli_detail

// Parses; nullopt when the program goes on, else the exit code to return (0 after --help).
inline std::optional<int> ParseCommandLine(CLI::App& app, const std::string& program, int argc,
                                           char** argv) {
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ExtrasError& e) {
    const CLI::App* command = cli_detail::SelectedCommand(app);
    std::cerr << program << ": " << e.what() << cli_detail::DidYouMean(app, app.remaining(true))
              << " (" << (command == &app ? program : program + " ... " + command->get_name())
              << " --help lists what it takes)\n";
    return kExitUsage;
  } catch (const CLI::ParseError& e) {
    // "A subcommand is required" after a misspelt one: the word is left over.
    std::cerr << program << ": " << e.what() << cli_detail::DidYouMean(app, app.remaining(true))
              << "\n";
    return kExitUsage;
  }
}

}  // namespace crosscut
