#pragma once
// Typed fields out of a parsed YAML document, with errors that name the file, the line,
// the field's path, the value and the rule: `ore.yaml:7: groups[1].mass_fraction=-0.2
// must be in (0, 1]`. The ore file reads through it; the scene and sweep-spec readers
// predate it and have their own copies of these checks.
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "yaml-cpp/yaml.h"

namespace dem {

class YamlReader {
 public:
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  // Parses `text`; a syntax error names the line.
  absl::StatusOr<YAML::Node> Load(const std::string& text) const;

  // `source:line: message` (the line of `at`, when it has one).
  absl::Status Error(const YAML::Node& at, const std::string& message) const;
  // `map` must be a map whose keys are among `allowed` (did-you-mean for the rest).
  absl::Status Keys(const YAML::Node& map, const std::string& path,
                    const std::vector<std::string>& allowed) const;
  // map[key] as a number in [lo, hi] (`lo_open`: lo itself excluded); `unit` for the
  // message. Absent: nullopt when !required, an error naming the key when required.
  absl::StatusOr<std::optional<double>> Number(const YAML::Node& map, const std::string& path,
                                               const std::string& key, double lo, double hi,
                                               bool lo_open, const std::string& unit,
                                               bool required) const;
  absl::StatusOr<std::optional<std::string>> Text(const YAML::Node& map, const std::string& path,
                                                  const std::string& key, bool required) const;

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

// "a.b" or "b" when the prefix is empty.
std::string YamlPath(const std::string& prefix, const std::string& key);
// 1-based line of a node, 0 when it has none.
int YamlLine(const YAML::Node& node);

}  // namespace dem
