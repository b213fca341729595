#pragma once
// What a client and a worker say, alike, when no server answers at their --server
// address: where they looked, and the two ways out.
#include <string>

#include "fmt/format.h"

namespace crosscut {

inline std::string UnreachableServer(const std::string& address, const std::string& detail) {
  return fmt::format("cannot reach a crosscut-server at {} ({})", address, detail);
}

inline std::string StartServerHint(const std::string& address) {
  return fmt::format(
      "if none runs there, start one with crosscut-server --listen {} --db FILE, or pass "
      "--server HOST:PORT",
      address);
}

}  // namespace crosscut
