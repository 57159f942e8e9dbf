#pragma once
// Each subcommand lives in its own src/cli/<name>.cpp and registers itself here with a static
// CommandRegistration, so adding a subcommand touches no shared file.
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace pebbledem::cli {

struct CommandSpec {
  std::string name;
  int order;  // position in --help
  // Adds the subcommand's options to `command` and returns the action to run when it is chosen.
  std::function<std::function<int()>(CLI::App& command)> setup;
  std::string description;
};

std::vector<CommandSpec>& command_registry();

struct CommandRegistration {
  explicit CommandRegistration(CommandSpec spec) { command_registry().push_back(std::move(spec)); }
};

}  // namespace pebbledem::cli
