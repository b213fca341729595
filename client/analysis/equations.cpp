#include "client/analysis/equations.h"

#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include "absl/strings/str_format.h"
#include "yaml-cpp/yaml.h"

namespace crosscut::analysis {

double Polynomial::Evaluate(const std::vector<double>& x) const {
  double y = 0.0;
  for (size_t t = 0; t < terms.size(); ++t) {
    double v = coefficients[t];
    for (int f : terms[t].factors) v *= x[f];
    y += v;
  }
  return y;
}

std::string Polynomial::ToString(const std::vector<std::string>& symbols) const {
  std::string s;
  for (size_t t = 0; t < terms.size(); ++t) {
    const double c = coefficients[t];
    if (s.empty()) {
      s = absl::StrFormat("%g", c);
    } else {
      s += absl::StrFormat(" %s %g", c < 0 ? "-" : "+", std::abs(c));
    }
    if (!terms[t].factors.empty()) s += "*" + terms[t].Name(symbols);
  }
  return s;
}

absl::StatusOr<Polynomial> ParsePolynomial(const std::string& text,
                                           const std::vector<std::string>& symbols,
                                           const std::string& where) {
  Polynomial p;
  size_t i = 0;
  auto skip = [&] {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  };
  auto bad = [&](const std::string& what) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: equation '%s': %s at character %d", where, text, what, i + 1));
  };
  skip();
  if (i == text.size()) return bad("empty");
  while (i < text.size()) {
    double sign = 1.0;
    skip();
    if (!p.terms.empty() || text[i] == '+' || text[i] == '-') {
      if (text[i] != '+' && text[i] != '-') return bad("expected + or -");
      sign = text[i] == '-' ? -1.0 : 1.0;
      ++i;
      skip();
    }
    double coefficient = 1.0;
    bool have_number = false;
    Term term;
    while (true) {
      skip();
      if (i < text.size() &&
          (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.')) {
        size_t used = 0;
        try {
          coefficient *= std::stod(text.substr(i), &used);
        } catch (const std::exception&) {
          return bad("bad number");
        }
        i += used;
        have_number = true;
      } else if (i < text.size() &&
                 (std::isalpha(static_cast<unsigned char>(text[i])) || text[i] == '_')) {
        size_t j = i;
        while (j < text.size() &&
               (std::isalnum(static_cast<unsigned char>(text[j])) || text[j] == '_'))
          ++j;
        const std::string name = text.substr(i, j - i);
        const auto it = std::find(symbols.begin(), symbols.end(), name);
        if (it == symbols.end()) return bad("'" + name + "' is no factor symbol");
        term.factors.push_back(static_cast<int>(it - symbols.begin()));
        i = j;
      } else {
        return bad("expected a number or a factor symbol");
      }
      skip();
      if (i < text.size() && text[i] == '*') {
        ++i;
        continue;
      }
      break;
    }
    if (!have_number && term.factors.empty()) return bad("empty term");
    std::sort(term.factors.begin(), term.factors.end());
    p.terms.push_back(term);
    p.coefficients.push_back(sign * coefficient);
    skip();
  }
  return p;
}

std::vector<std::string> CalibrationProblem::Symbols() const {
  std::vector<std::string> s;
  for (const CalibrationFactor& f : factors) s.push_back(f.symbol);
  return s;
}

std::vector<FactorRange> CalibrationProblem::Ranges() const {
  std::vector<FactorRange> r;
  for (const CalibrationFactor& f : factors) r.push_back({f.name, f.low, f.high});
  return r;
}

std::vector<Goal> CalibrationProblem::Goals() const {
  std::vector<Goal> g;
  for (const CalibrationResponse& r : responses) g.push_back(r.goal);
  return g;
}

Predictor CalibrationProblem::Predict() const {
  std::vector<Polynomial> equations;
  for (const CalibrationResponse& r : responses) equations.push_back(r.equation);
  return [equations](const std::vector<double>& x) {
    std::vector<double> y;
    for (const Polynomial& p : equations) y.push_back(p.Evaluate(x));
    return y;
  };
}

namespace {

absl::StatusOr<double> Number(const YAML::Node& node, const std::string& field) {
  if (!node || !node.IsScalar()) return absl::InvalidArgumentError(field + ": required number");
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: '%s' must be a number", field, node.Scalar()));
  }
}

absl::StatusOr<std::string> Text(const YAML::Node& node, const std::string& field) {
  if (!node || !node.IsScalar()) return absl::InvalidArgumentError(field + ": required string");
  return node.Scalar();
}

// The goal fields of responses[k]: low, target, high and the optional shapes and importance.
absl::StatusOr<Goal> ReadGoal(const YAML::Node& r, const std::string& where,
                              const std::string& name) {
  Goal goal;
  goal.response = name;
  absl::StatusOr<double> low = Number(r["low"], where + ".low");
  absl::StatusOr<double> target = Number(r["target"], where + ".target");
  absl::StatusOr<double> high = Number(r["high"], where + ".high");
  for (const absl::Status& s : {low.status(), target.status(), high.status()}) {
    if (!s.ok()) return s;
  }
  goal.low = *low;
  goal.target = *target;
  goal.high = *high;
  for (const auto& [key, field] : {std::pair{"shape_below", &goal.shape_below},
                                   std::pair{"shape_above", &goal.shape_above},
                                   std::pair{"importance", &goal.importance}}) {
    if (!r[key]) continue;
    absl::StatusOr<double> v = Number(r[key], where + "." + key);
    if (!v.ok()) return v.status();
    *field = *v;
  }
  if (absl::Status s = ValidateGoal(goal); !s.ok()) {
    return absl::InvalidArgumentError(where + " (" + name + "): " + std::string(s.message()));
  }
  return goal;
}

absl::StatusOr<YAML::Node> LoadYaml(const std::string& text, const std::string& what) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: line %d: not valid YAML: %s", what, e.mark.line + 1, e.msg));
  }
}

absl::StatusOr<std::string> ReadFile(const std::string& path, const std::string& option) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrFormat("%s=%s: cannot read the file", option, path));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

absl::StatusOr<std::vector<Goal>> ParseGoals(const std::string& yaml) {
  absl::StatusOr<YAML::Node> parsed = LoadYaml(yaml, "goals");
  if (!parsed.ok()) return parsed.status();
  const YAML::Node root = *parsed;
  if (!root["responses"] || !root["responses"].IsSequence() || root["responses"].size() == 0) {
    return absl::InvalidArgumentError(
        "goals: responses: a list of {name, low, target, high} is required");
  }
  std::vector<Goal> goals;
  for (size_t k = 0; k < root["responses"].size(); ++k) {
    const std::string where = absl::StrFormat("responses[%d]", k);
    absl::StatusOr<std::string> name = Text(root["responses"][k]["name"], where + ".name");
    if (!name.ok()) return name.status();
    absl::StatusOr<Goal> goal = ReadGoal(root["responses"][k], where, *name);
    if (!goal.ok()) return goal.status();
    goals.push_back(*goal);
  }
  return goals;
}

absl::StatusOr<std::vector<Goal>> LoadGoals(const std::string& path) {
  absl::StatusOr<std::string> text = ReadFile(path, "--goals");
  if (!text.ok()) return text.status();
  return ParseGoals(*text);
}

absl::StatusOr<CalibrationProblem> ParseCalibrationProblem(const std::string& yaml) {
  absl::StatusOr<YAML::Node> parsed = LoadYaml(yaml, "equations");
  if (!parsed.ok()) return parsed.status();
  const YAML::Node root = *parsed;
  CalibrationProblem problem;
  if (!root["factors"] || !root["factors"].IsSequence() || root["factors"].size() == 0) {
    return absl::InvalidArgumentError(
        "equations: factors: a list of {name, symbol, low, high} is required");
  }
  for (size_t k = 0; k < root["factors"].size(); ++k) {
    const YAML::Node f = root["factors"][k];
    const std::string where = absl::StrFormat("factors[%d]", k);
    CalibrationFactor factor;
    absl::StatusOr<std::string> name = Text(f["name"], where + ".name");
    absl::StatusOr<std::string> symbol = Text(f["symbol"], where + ".symbol");
    absl::StatusOr<double> low = Number(f["low"], where + ".low");
    absl::StatusOr<double> high = Number(f["high"], where + ".high");
    for (const absl::Status& s : {name.status(), symbol.status(), low.status(), high.status()}) {
      if (!s.ok()) return s;
    }
    if (!(*low < *high)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s (%s): low=%g must be below high=%g", where, *name, *low, *high));
    }
    problem.factors.push_back({*name, *symbol, *low, *high});
  }
  const std::vector<std::string> symbols = problem.Symbols();
  if (!root["responses"] || !root["responses"].IsSequence() || root["responses"].size() == 0) {
    return absl::InvalidArgumentError(
        "equations: responses: a list of {name, equation, low, target, high} is required");
  }
  for (size_t k = 0; k < root["responses"].size(); ++k) {
    const YAML::Node r = root["responses"][k];
    const std::string where = absl::StrFormat("responses[%d]", k);
    CalibrationResponse response;
    absl::StatusOr<std::string> name = Text(r["name"], where + ".name");
    if (!name.ok()) return name.status();
    response.name = *name;
    absl::StatusOr<std::string> equation = Text(r["equation"], where + ".equation");
    if (!equation.ok()) return equation.status();
    absl::StatusOr<Polynomial> p = ParsePolynomial(*equation, symbols, where + " (" + *name + ")");
    if (!p.ok()) return p.status();
    response.equation = *p;
    absl::StatusOr<Goal> goal = ReadGoal(r, where, *name);
    if (!goal.ok()) return goal.status();
    response.goal = *goal;
    problem.responses.push_back(response);
  }
  return problem;
}

absl::StatusOr<CalibrationProblem> LoadCalibrationProblem(const std::string& path) {
  absl::StatusOr<std::string> text = ReadFile(path, "--equations");
  if (!text.ok()) return text.status();
  return ParseCalibrationProblem(*text);
}

}  // namespace crosscut::analysis
