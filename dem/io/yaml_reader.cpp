#include "dem/io/yaml_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include "absl/strings/str_format.h"
#include "dem/model_spec.h"

namespace dem {
namespace {

std::string Shown(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsMap()) return "a map";
  if (n.IsSequence()) return absl::StrFormat("a list of %d items", n.size());
  return "'" + n.Scalar() + "'";
}

// Plain decimal or exponent notation only: from_chars is locale-free and does not accept
// the "0x", "nan" or "inf" spellings a lab spreadsheet should not produce by accident.
std::optional<double> FiniteNumber(std::string text) {
  if (!text.empty() && text[0] == '+') text.erase(0, 1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || end != text.data() + text.size() ||
      !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

}  // namespace

std::string YamlPath(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

int YamlLine(const YAML::Node& node) {
  try {
    if (!node.IsDefined()) return 0;
    const YAML::Mark mark = node.Mark();
    return mark.is_null() ? 0 : mark.line + 1;
  } catch (const YAML::Exception&) {
    return 0;
  }
}

absl::StatusOr<YAML::Node> YamlReader::Load(const std::string& text) const {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s:%d: not valid YAML: %s", source_, e.mark.is_null() ? 0 : e.mark.line + 1, e.msg));
  }
}

absl::Status YamlReader::Error(const YAML::Node& at, const std::string& message) const {
  const int line = YamlLine(at);
  return absl::InvalidArgumentError(line > 0 ? absl::StrFormat("%s:%d: %s", source_, line, message)
                                             : absl::StrFormat("%s: %s", source_, message));
}

absl::Status YamlReader::Keys(const YAML::Node& map, const std::string& path,
                              const std::vector<std::string>& allowed) const {
  const std::string where = path.empty() ? "(top)" : path;
  if (!map.IsMap()) {
    return Error(map, absl::StrFormat("%s: expected a map with keys %s, got %s", where,
                                      JoinNames(allowed), Shown(map)));
  }
  std::set<std::string> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const YAML::Node key = it->first;
    if (!key.IsScalar()) return Error(key, where + ": keys must be plain names");
    const std::string name = key.Scalar();
    if (!seen.insert(name).second) {
      return Error(key, absl::StrFormat("%s: key '%s' given twice", where, name));
    }
    if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
    const std::string closest = ClosestName(name, allowed);
    return Error(key, absl::StrFormat("%s: unknown key%s (allowed: %s)", YamlPath(path, name),
                                      closest.empty() ? "" : "; did you mean '" + closest + "'?",
                                      JoinNames(allowed)));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::optional<double>> YamlReader::Number(
    const YAML::Node& map, const std::string& path, const std::string& key, double lo, double hi,
    bool lo_open, const std::string& unit, bool required) const {
  const YAML::Node& const_map = map;
  const YAML::Node node = const_map[key];
  const std::string field = YamlPath(path, key);
  const std::string rule =
      absl::StrFormat("%s%g, %g]%s", lo_open ? "(" : "[", lo, hi, unit.empty() ? "" : " " + unit);
  if (!node.IsDefined() || node.IsNull()) {
    if (!required) return std::optional<double>();
    return Error(map, absl::StrFormat("%s: required (a number in %s)", field, rule));
  }
  const std::optional<double> value = node.IsScalar() ? FiniteNumber(node.Scalar()) : std::nullopt;
  if (!value) {
    return Error(node, absl::StrFormat("%s=%s must be a number in %s", field, Shown(node), rule));
  }
  if ((lo_open ? *value <= lo : *value < lo) || *value > hi) {
    return Error(node, absl::StrFormat("%s=%s must be in %s", field, node.Scalar(), rule));
  }
  return value;
}

absl::StatusOr<std::optional<std::string>> YamlReader::Text(const YAML::Node& map,
                                                            const std::string& path,
                                                            const std::string& key,
                                                            bool required) const {
  const YAML::Node& const_map = map;
  const YAML::Node node = const_map[key];
  const std::string field = YamlPath(path, key);
  if (!node.IsDefined() || node.IsNull()) {
    if (!required) return std::optional<std::string>();
    return Error(map, field + ": required (text)");
  }
  if (!node.IsScalar()) {
    return Error(node, absl::StrFormat("%s=%s must be text", field, Shown(node)));
  }
  return std::optional<std::string>(node.Scalar());
}

}  // namespace dem
