#pragma once
// A file written whole or not at all: beside its final name, then renamed into place, so
// that a reader never sees half of it and a failed write leaves the old one.
#include <filesystem>
#include <fstream>
#include <string>

#include "absl/status/status.h"
#include "fmt/format.h"

namespace crosscut {

inline absl::Status WriteFileWhole(const std::filesystem::path& path, const std::string& text,
                                   const std::string& what) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.flush();
    if (!out) return absl::UnavailableError(fmt::format("{}: cannot write {}", what, tmp.string()));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return absl::UnavailableError(
        fmt::format("{}: cannot rename {} to {}: {}", what, tmp.string(), path.string(), ec.message()));
  }
  return absl::OkStatus();
}

}  // namespace crosscut
