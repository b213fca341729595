#pragma once
// What the loop commands' files share (loop_commands.cpp, compare_command.cpp).
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/loop/loop_commands.h"
#include "dem/scenarios/measurable.h"

namespace crosscut::loop_detail {

// The session of `c`, or nullptr after saying on stderr why it could not open.
std::unique_ptr<ServiceSession> OpenSession(const LoopCommands& c, const std::string& what);
// Written beside `path` and renamed into place: whole or not at all.
absl::Status WriteWhole(const std::string& path, const std::string& text);
// A stored set's rows; on failure *rc is the exit code (Fail has said why).
absl::StatusOr<std::vector<dem::scenario::Measurement>> FetchSet(Client& client,
                                                                 const std::string& name,
                                                                 const std::string& what, int* rc);

int RunCompare(const LoopCommands& c);
int RunHistory(const LoopCommands& c);
int RunSynth(const LoopCommands& c);

}  // namespace crosscut::loop_detail
