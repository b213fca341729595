#include "dem/model_spec.h"

#include <algorithm>
#include <cctype>
#include <charconv>

#include "absl/strings/str_format.h"
#include "fmt/format.h"

namespace dem {
namespace {

constexpr Slot kSlots[] = {Slot::kNormal, Slot::kTangential, Slot::kRolling, Slot::kAdhesion,
                           Slot::kBody};

std::vector<std::string> SlotNames() {
  std::vector<std::string> names;
  for (Slot s : kSlots) names.emplace_back(SlotName(s));
  names.emplace_back("friction_load");
  return names;
}

std::vector<std::string> EffectNamesIn(Slot slot) {
  std::vector<std::string> names;
  for (const EffectEntry& e : EffectCatalogue()) {
    if (e.info.slot == slot) names.push_back(e.info.name);
  }
  return names;
}

std::vector<std::string> ParamNames(const EffectInfo& info) {
  std::vector<std::string> names;
  for (const ParamSpec& p : info.params) names.push_back(p.name);
  return names;
}

std::string DidYouMean(std::string_view name, const std::vector<std::string>& candidates) {
  const std::string closest = ClosestName(name, candidates);
  return closest.empty() ? "" : absl::StrFormat("; did you mean '%s'?", closest);
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// Splits on whitespace outside parentheses.
absl::StatusOr<std::vector<std::string_view>> SplitTerms(std::string_view text) {
  std::vector<std::string_view> terms;
  int depth = 0;
  size_t start = std::string_view::npos;
  for (size_t k = 0; k <= text.size(); ++k) {
    const bool end = k == text.size();
    const char c = end ? ' ' : text[k];
    if (c == '(') ++depth;
    if (c == ')' && --depth < 0) {
      return absl::InvalidArgumentError(
          absl::StrFormat("model: unbalanced ')' at character %d of \"%s\"", k + 1, text));
    }
    if (std::isspace(static_cast<unsigned char>(c)) && depth == 0) {
      if (start != std::string_view::npos) terms.push_back(text.substr(start, k - start));
      start = std::string_view::npos;
    } else if (start == std::string_view::npos) {
      start = k;
    }
  }
  if (depth != 0) {
    return absl::InvalidArgumentError(absl::StrFormat("model: unbalanced '(' in \"%s\"", text));
  }
  return terms;
}

absl::StatusOr<EffectUse> ParseEffect(Slot slot, std::string_view body) {
  std::string_view name = body;
  std::string_view args;
  if (const size_t open = body.find('('); open != std::string_view::npos) {
    if (body.back() != ')') {
      return absl::InvalidArgumentError(
          absl::StrFormat("model: %s: expected ')' at the end of \"%s\"", SlotName(slot), body));
    }
    name = body.substr(0, open);
    args = body.substr(open + 1, body.size() - open - 2);
  }
  const EffectEntry* entry = FindEffect(std::string(name));
  const std::vector<std::string> allowed = EffectNamesIn(slot);
  if (entry == nullptr) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "model: %s=%s: unknown effect%s; allowed in slot %s: %s", SlotName(slot), name,
        DidYouMean(name, allowed), SlotName(slot), JoinNames(allowed)));
  }
  if (entry->info.slot != slot) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "model: %s=%s: effect '%s' belongs in slot %s, not %s; allowed in slot %s: %s",
        SlotName(slot), name, name, SlotName(entry->info.slot), SlotName(slot), SlotName(slot),
        JoinNames(allowed)));
  }
  EffectUse use{entry, {}};
  const EffectInfo& info = entry->info;
  size_t pos = 0;
  while (pos < args.size()) {
    size_t comma = args.find(',', pos);
    if (comma == std::string_view::npos) comma = args.size();
    const std::string_view item = Trim(args.substr(pos, comma - pos));
    pos = comma + 1;
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string_view::npos) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "model: %s: parameter \"%s\" must be written name=value", info.name, item));
    }
    const std::string_view key = Trim(item.substr(0, eq));
    const int index = info.ParamIndex(std::string(key));
    if (index < 0) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "model: %s: unknown parameter '%s'%s; allowed: %s", info.name, key,
          DidYouMean(key, ParamNames(info)), JoinNames(ParamNames(info))));
    }
    if (use.given.count(index) != 0) {
      return absl::InvalidArgumentError(
          absl::StrFormat("model: %s: parameter '%s' given twice", info.name, key));
    }
    const std::string where = absl::StrFormat("model: %s", info.name);
    absl::StatusOr<double> value = ParseParamValue(info.params[index], Trim(item.substr(eq + 1)), where);
    if (!value.ok()) return value.status();
    use.given[index] = *value;
  }
  for (size_t k = 0; k < info.params.size(); ++k) {
    if (info.params[k].required && use.given.count(static_cast<int>(k)) == 0) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "model: %s: missing parameter '%s' (%s, %s, range [%g, %g])", info.name,
          info.params[k].name, info.params[k].description, info.params[k].unit, info.params[k].min,
          info.params[k].max));
    }
  }
  return use;
}

std::string FormatUse(const EffectUse& use) {
  std::string out = use.info().name;
  if (use.given.empty()) return out;
  out += '(';
  bool first = true;
  for (const auto& [index, value] : use.given) {
    if (!first) out += ',';
    first = false;
    const ParamSpec& spec = use.info().params[index];
    out += spec.name + "=" + FormatParamValue(spec, value);
  }
  out += ')';
  return out;
}

}  // namespace

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (size_t k = 0; k < names.size(); ++k) out += (k ? ", " : "") + names[k];
  return out;
}

std::string ClosestName(std::string_view name, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_distance = std::max<size_t>(3, name.size() / 3) + 1;
  for (const std::string& c : candidates) {
    std::vector<size_t> row(c.size() + 1);
    for (size_t j = 0; j <= c.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= name.size(); ++i) {
      size_t diagonal = row[0];
      row[0] = i;
      for (size_t j = 1; j <= c.size(); ++j) {
        const size_t above = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (name[i - 1] != c[j - 1])});
        diagonal = above;
      }
    }
    if (row[c.size()] < best_distance) {
      best_distance = row[c.size()];
      best = c;
    }
  }
  return best;
}

absl::Status CheckParamValue(const ParamSpec& spec, double value, std::string_view where) {
  if (!(value >= spec.min && value <= spec.max)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: %s=%g must be in [%g, %g]%s", where, spec.name, value, spec.min, spec.max,
        spec.unit == "-" ? "" : " " + spec.unit));
  }
  return absl::OkStatus();
}

absl::StatusOr<double> ParseParamValue(const ParamSpec& spec, std::string_view text,
                                       std::string_view where) {
  if (!spec.choices.empty()) {
    for (size_t k = 0; k < spec.choices.size(); ++k) {
      if (spec.choices[k] == text) return static_cast<double>(k);
    }
    return absl::InvalidArgumentError(absl::StrFormat("%s: %s=%s unknown%s; allowed: %s", where,
                                                      spec.name, text,
                                                      DidYouMean(text, spec.choices),
                                                      JoinNames(spec.choices)));
  }
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: %s=%s is not a number (%s, range [%g, %g] %s)", where, spec.name, text,
        spec.description, spec.min, spec.max, spec.unit));
  }
  if (absl::Status s = CheckParamValue(spec, value, where); !s.ok()) return s;
  return value;
}

std::string FormatParamValue(const ParamSpec& spec, double value) {
  if (!spec.choices.empty()) return spec.choices[static_cast<size_t>(value)];
  return fmt::format("{}", value);
}

absl::StatusOr<ModelSpec> ParseModelSpec(std::string_view text) {
  absl::StatusOr<std::vector<std::string_view>> terms = SplitTerms(text);
  if (!terms.ok()) return terms.status();
  ModelSpec model;
  for (std::string_view term : *terms) {
    const size_t eq = term.find('=');
    if (eq == std::string_view::npos) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "model: term \"%s\" must be slot=effect; slots: %s", term, JoinNames(SlotNames())));
    }
    const std::string_view slot_name = term.substr(0, eq);
    const std::string_view body = term.substr(eq + 1);
    if (slot_name == "friction_load") {
      if (body == "repulsive") {
        model.friction_load = FrictionLoad::kRepulsive;
      } else if (body == "net") {
        model.friction_load = FrictionLoad::kNet;
      } else {
        return absl::InvalidArgumentError(absl::StrFormat(
            "model: friction_load=%s unknown; allowed: repulsive, net", body));
      }
      continue;
    }
    std::optional<Slot> slot;
    for (Slot s : kSlots) {
      if (slot_name == SlotName(s)) slot = s;
    }
    if (!slot) {
      return absl::InvalidArgumentError(absl::StrFormat("model: unknown slot '%s'%s; slots: %s",
                                                        slot_name,
                                                        DidYouMean(slot_name, SlotNames()),
                                                        JoinNames(SlotNames())));
    }
    absl::StatusOr<EffectUse> use = ParseEffect(*slot, body);
    if (!use.ok()) return use.status();
    auto place_single = [&](std::optional<EffectUse>& target) -> absl::Status {
      if (target) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "model: slot %s holds one effect; got %s and %s", slot_name,
            target->info().name, use->info().name));
      }
      target = *use;
      return absl::OkStatus();
    };
    absl::Status placed = absl::OkStatus();
    switch (*slot) {
      case Slot::kNormal: placed = place_single(model.normal); break;
      case Slot::kTangential: placed = place_single(model.tangential); break;
      case Slot::kRolling: placed = place_single(model.rolling); break;
      case Slot::kAdhesion:
      case Slot::kBody: {
        auto& list = *slot == Slot::kAdhesion ? model.adhesion : model.body;
        for (const EffectUse& existing : list) {
          if (existing.entry == use->entry) {
            return absl::InvalidArgumentError(
                absl::StrFormat("model: effect %s given twice", use->info().name));
          }
        }
        list.push_back(*use);
        break;
      }
    }
    if (!placed.ok()) return placed;
  }
  if (!model.normal) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "model: slot normal is required; allowed: %s", JoinNames(EffectNamesIn(Slot::kNormal))));
  }
  return model;
}

std::vector<const EffectUse*> ModelSpec::Effects() const {
  std::vector<const EffectUse*> out;
  for (const auto* single : {&normal, &tangential, &rolling}) {
    if (*single) out.push_back(&**single);
  }
  for (const EffectUse& u : adhesion) out.push_back(&u);
  for (const EffectUse& u : body) out.push_back(&u);
  return out;
}

std::vector<EffectUse*> ModelSpec::MutableEffects() {
  std::vector<EffectUse*> out;
  for (auto* single : {&normal, &tangential, &rolling}) {
    if (*single) out.push_back(&**single);
  }
  for (EffectUse& u : adhesion) out.push_back(&u);
  for (EffectUse& u : body) out.push_back(&u);
  return out;
}

ModelSpec WithEveryParameter(ModelSpec spec) {
  for (EffectUse* use : spec.MutableEffects()) {
    for (size_t k = 0; k < use->info().params.size(); ++k) {
      const ParamSpec& p = use->info().params[k];
      if (p.required || !p.follows.empty()) continue;
      use->given.emplace(static_cast<int>(k), p.default_value);
    }
  }
  return spec;
}

std::string ModelSpec::ToString() const {
  std::string out;
  for (const EffectUse* use : Effects()) {
    if (!out.empty()) out += ' ';
    out += std::string(SlotName(use->info().slot)) + "=" + FormatUse(*use);
  }
  if (friction_load == FrictionLoad::kNet) out += " friction_load=net";
  return out;
}

absl::StatusOr<std::pair<EffectUse*, int>> FindModelParam(ModelSpec& model,
                                                          std::string_view qualified_name) {
  std::string_view effect_name;
  std::string_view param_name = qualified_name;
  if (const size_t dot = qualified_name.find('.'); dot != std::string_view::npos) {
    effect_name = qualified_name.substr(0, dot);
    param_name = qualified_name.substr(dot + 1);
  }
  std::vector<std::pair<EffectUse*, int>> matches;
  std::vector<std::string> all;
  for (EffectUse* use : model.MutableEffects()) {
    for (size_t k = 0; k < use->info().params.size(); ++k) {
      all.push_back(use->info().name + "." + use->info().params[k].name);
      if (!effect_name.empty() && use->info().name != effect_name) continue;
      if (use->info().params[k].name == param_name) matches.emplace_back(use, static_cast<int>(k));
    }
  }
  if (matches.size() == 1) return matches.front();
  if (matches.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "parameter '%s' is not a parameter of the model's effects%s; allowed: %s", qualified_name,
        DidYouMean(qualified_name, all), JoinNames(all)));
  }
  return absl::InvalidArgumentError(absl::StrFormat(
      "parameter '%s' is ambiguous; name it as effect.parameter", qualified_name));
}

absl::StatusOr<std::pair<EffectUse*, int>> FindModelParamByRole(ModelSpec& model,
                                                                std::string_view role) {
  std::vector<std::pair<EffectUse*, int>> matches;
  std::vector<std::string> names;
  for (EffectUse* use : model.MutableEffects()) {
    for (size_t k = 0; k < use->info().params.size(); ++k) {
      if (use->info().params[k].role != role) continue;
      matches.emplace_back(use, static_cast<int>(k));
      names.push_back(use->info().name + "." + use->info().params[k].name);
    }
  }
  if (matches.size() == 1) return matches.front();
  if (matches.empty()) {
    return absl::NotFoundError(
        absl::StrFormat("no effect of the model has a parameter that is its %s", role));
  }
  return absl::InvalidArgumentError(absl::StrFormat(
      "the %s is ambiguous: %s all declare it; name one as effect.parameter", role,
      JoinNames(names)));
}

}  // namespace dem
