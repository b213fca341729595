#include "dem/io/yaml_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "dem/model_spec.h"

namespace dem {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Decimal or exponent notation, and YAML's .inf spellings: from_chars is locale-free and
// does not accept the "0x" spellings a lab spreadsheet should not produce by accident.
// NaN is never a value of a field.
std::optional<double> ParseDouble(std::string text) {
  for (const char* inf : {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF"}) {
    if (text == inf) return kInf;
  }
  for (const char* inf : {"-.inf", "-.Inf", "-.INF"}) {
    if (text == inf) return -kInf;
  }
  if (!text.empty() && text[0] == '+') text.erase(0, 1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || end != text.data() + text.size() ||
      std::isnan(value)) {
    return std::nullopt;
  }
  return value;
}

// A whole number: integer text, or a whole number in decimal or exponent notation (a
// sweep spec's `replicates: 3.0` has always meant 3). Doubles only up to 2^53, where
// they still hold every whole number exactly.
std::optional<int64_t> ParseInt(std::string text) {
  std::string digits = text;
  if (!digits.empty() && digits[0] == '+') digits.erase(0, 1);
  int64_t value = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (!digits.empty() && error == std::errc() && end == digits.data() + digits.size()) return value;
  const std::optional<double> v = ParseDouble(text);
  if (!v || *v != std::floor(*v) || std::abs(*v) > 9007199254740992.0) return std::nullopt;
  return static_cast<int64_t>(*v);
}

// An integer too large for int64 is still a whole number out of range, not "no number".
bool IsWholeNumberText(const std::string& text) {
  const std::optional<double> v = ParseDouble(text);
  return v && std::isfinite(*v) && *v == std::floor(*v);
}

std::string StripComment(const std::string& line) {
  if (!line.empty() && line[0] == '#') return "";
  const size_t hash = line.find(" #");
  return hash == std::string::npos ? line : line.substr(0, hash);
}

// The key path of block-style line `line` (1-based), from the indentation of the lines up
// to it: enough to say under which key a syntax error is when the document has no tree.
// Flow collections ({...}, [...]) end the path at their key.
std::string PathAtLine(const std::string& text, int line) {
  struct Entry {
    size_t indent;
    std::string key;  // empty for a list item
    size_t index;
  };
  std::vector<Entry> stack;
  std::istringstream in(text);
  std::string raw;
  for (int n = 1; n <= line && std::getline(in, raw); ++n) {
    const std::string content_line = StripComment(raw);
    size_t indent = content_line.find_first_not_of(' ');
    if (indent == std::string::npos) continue;
    std::string c = content_line.substr(indent);
    while (c == "-" || c.rfind("- ", 0) == 0) {
      while (!stack.empty() && stack.back().indent > indent) stack.pop_back();
      size_t index = 0;
      if (!stack.empty() && stack.back().indent == indent && stack.back().key.empty()) {
        index = stack.back().index + 1;
        stack.pop_back();
      }
      stack.push_back({indent, "", index});
      const size_t next = c.find_first_not_of(' ', 1);
      if (next == std::string::npos) break;
      indent += next;
      c = c.substr(next);
    }
    const size_t colon = c.find(':');
    if (c.empty() || c[0] == '-' || c[0] == '{' || c[0] == '[' || c[0] == '"' || c[0] == '\'' ||
        colon == std::string::npos || (colon + 1 < c.size() && c[colon + 1] != ' ')) {
      continue;
    }
    // A key ends every entry at its indentation or deeper, a list at its own dash's too.
    while (!stack.empty() && stack.back().indent >= indent) stack.pop_back();
    stack.push_back({indent, c.substr(0, colon), 0});
  }
  std::string path;
  for (const Entry& e : stack) {
    path = e.key.empty() ? YamlIndex(path, e.index) : YamlPath(path, e.key);
  }
  return path;
}

}  // namespace

YamlRange YamlRange::Closed(double lo, double hi, std::string unit) {
  return {lo, hi, false, false, std::move(unit)};
}

YamlRange YamlRange::OpenLow(double lo, double hi, std::string unit) {
  return {lo, hi, true, false, std::move(unit)};
}

YamlRange YamlRange::Finite() { return {-kInf, kInf, true, true, ""}; }

bool YamlRange::Contains(double v) const {
  return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
}

std::string YamlRange::Rule() const {
  const std::string u = unit.empty() ? "" : " " + unit;
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return absl::StrCat("in ", lo_open ? "(" : "[", YamlNumber(lo), ", ", YamlNumber(hi),
                        hi_open ? ")" : "]", u);
  }
  if (has_lo) return absl::StrCat(lo_open ? "> " : ">= ", YamlNumber(lo), u);
  if (has_hi) return absl::StrCat(hi_open ? "< " : "<= ", YamlNumber(hi), u);
  return lo_open || hi_open ? "finite" : "";
}

std::string YamlRange::NumberRule() const {
  const std::string rule = Rule();
  if (rule.empty()) return "a number";
  if (rule == "finite") return "a finite number";
  return "a number " + rule;
}

std::string YamlPath(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

std::string YamlIndex(const std::string& prefix, size_t k) {
  return absl::StrFormat("%s[%d]", prefix, k);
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

std::string YamlShown(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return node.Scalar().empty() ? "''" : node.Scalar();
  YAML::Emitter out;
  out << YAML::Flow << node;
  std::string text = out.c_str();
  if (text.size() > 60) text = text.substr(0, 56) + " ...";
  return text;
}

std::string YamlNumber(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // Five digits still read at a glance (a density of 30000 kg/m^3); beyond, exponents.
  const bool scientific = std::abs(v) >= 1e5 || (v != 0.0 && std::abs(v) < 1e-3);
  std::string s = scientific ? absl::StrFormat("%.5e", v) : absl::StrFormat("%g", v);
  const size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mantissa = s.substr(0, e);
  if (mantissa.find('.') != std::string::npos) {
    while (mantissa.back() == '0') mantissa.pop_back();
    if (mantissa.back() == '.') mantissa.pop_back();
  }
  std::string exponent = s.substr(e + 1);
  const bool negative = !exponent.empty() && exponent[0] == '-';
  if (!exponent.empty() && (exponent[0] == '-' || exponent[0] == '+')) exponent.erase(0, 1);
  while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
  return mantissa + "e" + (negative ? "-" : "") + exponent;
}

absl::StatusOr<YAML::Node> YamlReader::Load(const std::string& text) const {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    if (e.mark.is_null()) {
      return absl::InvalidArgumentError(absl::StrFormat("%s: not valid YAML: %s", source_, e.msg));
    }
    const std::string path = PathAtLine(text, e.mark.line + 1);
    return absl::InvalidArgumentError(
        absl::StrFormat("%s:%d: %s: not valid YAML: %s (column %d)", source_, e.mark.line + 1,
                        path.empty() ? "(top)" : path, e.msg, e.mark.column + 1));
  }
}

absl::Status YamlReader::Error(const YAML::Node& at, const std::string& message) const {
  const int line = YamlLine(at);
  return absl::InvalidArgumentError(line > 0 ? absl::StrFormat("%s:%d: %s", source_, line, message)
                                             : absl::StrFormat("%s: %s", source_, message));
}

absl::Status YamlReader::MustBe(const YAML::Node& at, const std::string& path,
                                const std::string& rule, const std::string& closest) const {
  return Error(at, absl::StrFormat("%s=%s must be %s%s", path, YamlShown(at), rule,
                                   closest.empty() ? "" : "; did you mean '" + closest + "'?"));
}

absl::Status YamlReader::Missing(const YamlField& f, const std::string& what) const {
  return Error(f.parent, absl::StrFormat("%s: required (%s)", f.path, what));
}

YamlField YamlReader::Get(const YAML::Node& map, const std::string& prefix,
                          const std::string& key) {
  // The const lookup: a missing key stays undefined instead of being added to the map.
  const YAML::Node& const_map = map;
  return {map.IsMap() ? const_map[key] : YAML::Node(YAML::NodeType::Undefined), map,
          YamlPath(prefix, key)};
}

YamlField YamlReader::Item(const YamlField& list, size_t k) {
  const YAML::Node& const_list = list.node;
  return {const_list[k], list.node, YamlIndex(list.path, k)};
}

absl::Status YamlReader::Keys(const YAML::Node& map, const std::string& path,
                              const std::vector<std::string>& allowed) const {
  const std::string where = path.empty() ? "(top)" : path;
  if (!map.IsMap()) return MustBe(map, where, "a map with keys " + JoinNames(allowed));
  std::set<std::string> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const YAML::Node key = it->first;
    if (!key.IsScalar()) return MustBe(key, where + " key", "a plain name");
    const std::string name = key.Scalar();
    if (!seen.insert(name).second) return Error(key, YamlPath(path, name) + ": key given twice");
    if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
    const std::string closest = ClosestName(name, allowed);
    return Error(key, absl::StrFormat("%s: unknown key%s (allowed: %s)", YamlPath(path, name),
                                      closest.empty() ? "" : "; did you mean '" + closest + "'?",
                                      JoinNames(allowed)));
  }
  return absl::OkStatus();
}

absl::Status YamlReader::List(const YamlField& f, size_t min_items, size_t max_items,
                              const std::string& what, bool required) const {
  if (!f.present()) return required ? Missing(f, what) : absl::OkStatus();
  if (!f.node.IsSequence() || f.node.size() < min_items || f.node.size() > max_items) {
    return MustBe(f.node, f.path, what);
  }
  return absl::OkStatus();
}

absl::Status YamlReader::Number(const YamlField& f, const YamlRange& range, double* out,
                                bool required) const {
  if (!f.present()) return required ? Missing(f, range.NumberRule()) : absl::OkStatus();
  const std::optional<double> v = f.node.IsScalar() ? ParseDouble(f.node.Scalar()) : std::nullopt;
  if (!v) return MustBe(f.node, f.path, range.NumberRule());
  if (!range.Contains(*v)) return MustBe(f.node, f.path, range.Rule());
  *out = *v;
  return absl::OkStatus();
}

absl::Status YamlReader::Integer(const YamlField& f, int64_t lo, int64_t hi, int64_t* out,
                                 bool required) const {
  const std::string range = absl::StrFormat("in [%d, %d]", lo, hi);
  if (!f.present()) return required ? Missing(f, "a whole number " + range) : absl::OkStatus();
  const std::optional<int64_t> v = f.node.IsScalar() ? ParseInt(f.node.Scalar()) : std::nullopt;
  if (!v) {
    const bool whole = f.node.IsScalar() && IsWholeNumberText(f.node.Scalar());
    return MustBe(f.node, f.path, whole ? range : "a whole number " + range);
  }
  if (*v < lo || *v > hi) return MustBe(f.node, f.path, range);
  *out = *v;
  return absl::OkStatus();
}

absl::Status YamlReader::Boolean(const YamlField& f, bool* out, bool required) const {
  if (!f.present()) return required ? Missing(f, "true or false") : absl::OkStatus();
  if (f.node.IsScalar()) {
    const std::string& s = f.node.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") {
      *out = true;
      return absl::OkStatus();
    }
    if (s == "false" || s == "False" || s == "FALSE") {
      *out = false;
      return absl::OkStatus();
    }
  }
  return MustBe(f.node, f.path, "true or false");
}

absl::Status YamlReader::Text(const YamlField& f, std::string* out, bool required) const {
  if (!f.present()) return required ? Missing(f, "text") : absl::OkStatus();
  if (!f.node.IsScalar()) return MustBe(f.node, f.path, "text");
  *out = f.node.Scalar();
  return absl::OkStatus();
}

absl::Status YamlReader::Choice(const YamlField& f, const std::vector<std::string>& allowed,
                                std::string* out, bool required) const {
  const std::string rule = "one of " + JoinNames(allowed);
  if (!f.present()) return required ? Missing(f, rule) : absl::OkStatus();
  if (!f.node.IsScalar()) return MustBe(f.node, f.path, rule);
  const std::string& v = f.node.Scalar();
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
    return MustBe(f.node, f.path, rule, ClosestName(v, allowed));
  }
  *out = v;
  return absl::OkStatus();
}

absl::StatusOr<std::optional<double>> YamlReader::Number(const YAML::Node& map,
                                                         const std::string& path,
                                                         const std::string& key,
                                                         const YamlRange& range,
                                                         bool required) const {
  double v = 0.0;
  const YamlField f = Get(map, path, key);
  if (absl::Status s = Number(f, range, &v, required); !s.ok()) return s;
  return f.present() ? std::optional<double>(v) : std::nullopt;
}

absl::StatusOr<std::optional<std::string>> YamlReader::Text(const YAML::Node& map,
                                                            const std::string& path,
                                                            const std::string& key,
                                                            bool required) const {
  std::string v;
  const YamlField f = Get(map, path, key);
  if (absl::Status s = Text(f, &v, required); !s.ok()) return s;
  return f.present() ? std::optional<std::string>(v) : std::nullopt;
}

}  // namespace dem
