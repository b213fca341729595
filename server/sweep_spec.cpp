#include "server/sweep_spec.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "absl/strings/str_format.h"
#include "dem/io/yaml_reader.h"
#include "dem/model_spec.h"
#include "dem/scenarios/ore.h"
#include "yaml-cpp/yaml.h"

namespace crosscut {
namespace {

using dem::scenario::ScenarioRun;

absl::Status Bad(const std::string& field, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrFormat("sweep spec: %s: %s", field, what));
}

std::string Shown(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  YAML::Emitter out;
  out << YAML::Flow << node;
  return out.c_str();
}

absl::Status CheckKeys(const YAML::Node& map, const std::string& where,
                       const std::vector<std::string>& allowed) {
  for (const auto& entry : map) {
    const std::string key = entry.first.as<std::string>();
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    const std::string closest = dem::ClosestName(key, allowed);
    return Bad(where.empty() ? key : where + "." + key,
               absl::StrFormat("unknown field%s (allowed: %s)",
                               closest.empty() ? "" : "; did you mean '" + closest + "'?",
                               dem::JoinNames(allowed)));
  }
  return absl::OkStatus();
}

absl::StatusOr<double> Number(const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) return Bad(field, Shown(node) + " must be a number");
  try {
    const double v = node.as<double>();
    if (!std::isfinite(v)) return Bad(field, Shown(node) + " must be a finite number");
    return v;
  } catch (const YAML::Exception&) {
    return Bad(field, Shown(node) + " must be a number");
  }
}

absl::StatusOr<int64_t> Integer(const YAML::Node& node, const std::string& field, int64_t lo,
                                int64_t hi) {
  absl::StatusOr<double> v = Number(node, field);
  if (!v.ok()) return v.status();
  if (*v != std::floor(*v) || *v < double(lo) || *v > double(hi)) {
    return Bad(field, absl::StrFormat("%s must be an integer in [%d, %d]", Shown(node), lo, hi));
  }
  return static_cast<int64_t>(*v);
}

absl::StatusOr<std::string> Text(const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) return Bad(field, Shown(node) + " must be a string");
  return node.Scalar();
}

// Ordered name -> value pairs of a YAML map of numbers.
absl::StatusOr<std::vector<std::pair<std::string, double>>> NumberMap(const YAML::Node& node,
                                                                      const std::string& field) {
  std::vector<std::pair<std::string, double>> out;
  if (!node) return out;
  if (!node.IsMap()) return Bad(field, Shown(node) + " must be a map of parameter: number");
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    absl::StatusOr<double> v = Number(entry.second, field + "." + key);
    if (!v.ok()) return v.status();
    out.emplace_back(key, *v);
  }
  return out;
}

std::string Level(double v) { return absl::StrFormat("%g", v); }

std::string Point(const std::vector<std::pair<std::string, double>>& values) {
  std::string s;
  for (const auto& [name, v] : values) s += (s.empty() ? "" : " ") + name + "=" + Level(v);
  return s;
}

struct DesignPoint {
  std::string parameter, level;
  std::optional<double> level_value;
  std::vector<std::pair<std::string, double>> values;
  std::string field;  // where in the spec, for errors
};

absl::StatusOr<std::vector<DesignPoint>> ExpandDesign(const YAML::Node& design) {
  std::vector<DesignPoint> points;
  if (!design) {
    points.push_back({"baseline", "base", std::nullopt, {}, "base"});
    return points;
  }
  if (!design.IsMap()) return Bad("design", Shown(design) + " must be a map");
  if (absl::Status s = CheckKeys(design, "design", {"kind", "factors", "points"}); !s.ok())
    return s;
  absl::StatusOr<std::string> kind =
      design["kind"] ? Text(design["kind"], "design.kind") : std::string("one_factor");
  if (!kind.ok()) return kind.status();
  const std::vector<std::string> kinds = {"one_factor", "full_factorial", "list"};
  if (std::find(kinds.begin(), kinds.end(), *kind) == kinds.end()) {
    return Bad("design.kind",
               absl::StrFormat("'%s' must be one of %s", *kind, dem::JoinNames(kinds)));
  }
  if (*kind == "list") {
    const YAML::Node list = design["points"];
    if (!list || !list.IsSequence() || list.size() == 0) {
      return Bad("design.points",
                 "a list design needs a non-empty list of points (maps of parameter: number)");
    }
    for (size_t k = 0; k < list.size(); ++k) {
      const std::string field = absl::StrFormat("design.points[%d]", k);
      absl::StatusOr<std::vector<std::pair<std::string, double>>> values =
          NumberMap(list[k], field);
      if (!values.ok()) return values.status();
      points.push_back({"design", Point(*values), std::nullopt, *values, field});
    }
    return points;
  }
  const YAML::Node factors = design["factors"];
  if (!factors || !factors.IsMap() || factors.size() == 0) {
    return Bad("design.factors", "needs a map of parameter: [levels]");
  }
  std::vector<std::pair<std::string, std::vector<double>>> levels;
  for (const auto& entry : factors) {
    const std::string name = entry.first.as<std::string>();
    const std::string field = "design.factors." + name;
    if (!entry.second.IsSequence() || entry.second.size() == 0) {
      return Bad(field, Shown(entry.second) + " must be a non-empty list of levels");
    }
    std::vector<double> values;
    for (size_t k = 0; k < entry.second.size(); ++k) {
      absl::StatusOr<double> v = Number(entry.second[k], absl::StrFormat("%s[%d]", field, k));
      if (!v.ok()) return v.status();
      values.push_back(*v);
    }
    levels.emplace_back(name, values);
  }
  if (*kind == "one_factor") {
    for (const auto& [name, values] : levels) {
      for (size_t k = 0; k < values.size(); ++k) {
        points.push_back({name,
                          Level(values[k]),
                          values[k],
                          {{name, values[k]}},
                          absl::StrFormat("design.factors.%s[%d]", name, k)});
      }
    }
    return points;
  }
  // Full factorial, the first factor varying slowest.
  std::vector<size_t> index(levels.size(), 0);
  while (true) {
    std::vector<std::pair<std::string, double>> values;
    for (size_t f = 0; f < levels.size(); ++f)
      values.emplace_back(levels[f].first, levels[f].second[index[f]]);
    points.push_back({"design", Point(values), std::nullopt, values, "design.factors"});
    size_t f = levels.size();
    while (f > 0) {
      --f;
      if (++index[f] < levels[f].second.size()) break;
      index[f] = 0;
      if (f == 0) return points;
    }
  }
}

std::string CanonicalJob(const ScenarioRun& run) {
  std::string s = absl::StrFormat("%s|%s|%s|%d|", run.scenario, dem::scenario::ScaleName(run.scale),
                                  run.model_spec, run.seed);
  for (const auto& [name, v] : run.parameters) s += absl::StrFormat("%s=%.17g;", name, v);
  // Only a job with an ore of its own adds it, so the paper-ore jobs keep their keys (and
  // the results already stored under them).
  if (run.ore) s += "|ore=" + dem::scenario::OreYaml(*run.ore);
  return s;
}

// The spec's `model:` and `ore:`, checked here rather than in the first job, so their
// errors are not blamed on a factor.
absl::Status ParseModelAndOre(const YAML::Node& root, SweepPlan& plan) {
  if (root["model"]) {
    absl::StatusOr<std::string> model = Text(root["model"], "model");
    if (!model.ok()) return model.status();
    // The parser's messages begin with "model: " themselves.
    if (absl::StatusOr<dem::ModelSpec> m = dem::scenario::ParseModelOrName(*model); !m.ok()) {
      return absl::InvalidArgumentError("sweep spec: " + std::string(m.status().message()));
    }
    plan.model_spec = *model;
  }
  if (root["ore"]) {
    if (root["ore"].IsScalar()) {
      return Bad("ore", Shown(root["ore"]) +
                            " is a file name, which the server cannot read: submit the spec "
                            "with crosscut submit or run (they put the file's ore in its place), "
                            "or write the ore's map here (docs/ores.md)");
    }
    const dem::YamlReader reader("sweep spec");
    absl::StatusOr<dem::scenario::Ore> ore = dem::scenario::ParseOreNode(root["ore"], reader, "ore");
    if (!ore.ok()) return ore.status();
    plan.ore = *ore;
  }
  return absl::OkStatus();
}

}  // namespace

std::string Fnv1a64Hex(const std::string& text) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return absl::StrFormat("%016x", h);
}

absl::StatusOr<SweepPlan> PlanSweep(const std::string& yaml, const SweepLimits& limits) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    return Bad(absl::StrFormat("line %d", e.mark.line + 1),
               std::string("not valid YAML: ") + e.msg);
  }
  if (!root.IsMap()) return Bad("(top)", "the spec must be a YAML map with at least 'scenario'");
  if (absl::Status s = CheckKeys(
          root, "",
          {"name", "scenario", "scale", "model", "ore", "replicates", "seeds", "base", "design"});
      !s.ok()) {
    return s;
  }
  SweepPlan plan;
  if (!root["scenario"]) {
    return Bad("scenario", absl::StrFormat("required (one of %s)",
                                           dem::JoinNames(dem::scenario::ScenarioNames())));
  }
  // One scenario, or a list of them that share the design (the three lab tests of a
  // calibration).
  const YAML::Node scenario_node = root["scenario"];
  if (scenario_node.IsSequence()) {
    if (scenario_node.size() == 0)
      return Bad("scenario", "an empty list; name at least one scenario");
    for (size_t k = 0; k < scenario_node.size(); ++k) {
      absl::StatusOr<std::string> s = Text(scenario_node[k], absl::StrFormat("scenario[%d]", k));
      if (!s.ok()) return s.status();
      plan.scenarios.push_back(*s);
    }
  } else {
    absl::StatusOr<std::string> s = Text(scenario_node, "scenario");
    if (!s.ok()) return s.status();
    plan.scenarios.push_back(*s);
  }
  for (const std::string& s : plan.scenarios) {
    if (absl::StatusOr<std::vector<dem::scenario::ScenarioParameter>> known =
            dem::scenario::ScenarioParameters(s);
        !known.ok()) {
      return absl::InvalidArgumentError("sweep spec: " + std::string(known.status().message()));
    }
    plan.scenario += (plan.scenario.empty() ? "" : ",") + s;
  }
  absl::StatusOr<std::string> name =
      root["name"] ? Text(root["name"], "name") : std::string(plan.scenario + " sweep");
  if (!name.ok()) return name.status();
  plan.name = *name;
  absl::StatusOr<std::string> scale =
      root["scale"] ? Text(root["scale"], "scale") : std::string("smoke");
  if (!scale.ok()) return scale.status();
  absl::StatusOr<dem::scenario::Scale> parsed_scale = dem::scenario::ParseScale(*scale);
  if (!parsed_scale.ok()) return Bad("scale", std::string(parsed_scale.status().message()));
  plan.scale_name = *scale;
  if (absl::Status st = ParseModelAndOre(root, plan); !st.ok()) return st;
  if (root["replicates"]) {
    absl::StatusOr<int64_t> r = Integer(root["replicates"], "replicates", 1, 100);
    if (!r.ok()) return r.status();
    plan.replicates = static_cast<int>(*r);
  }
  // Paired seeds: replicate k runs with seed first + k - 1 at every level, so the
  // difference between two levels is not seed noise. Distinct: every job its own seed.
  std::string policy = "paired";
  int64_t first_seed = 1;
  if (const YAML::Node seeds = root["seeds"]; seeds) {
    if (!seeds.IsMap()) return Bad("seeds", Shown(seeds) + " must be a map {policy, first}");
    if (absl::Status s = CheckKeys(seeds, "seeds", {"policy", "first"}); !s.ok()) return s;
    if (seeds["policy"]) {
      absl::StatusOr<std::string> p = Text(seeds["policy"], "seeds.policy");
      if (!p.ok()) return p.status();
      if (*p != "paired" && *p != "distinct") {
        return Bad("seeds.policy", absl::StrFormat("'%s' must be paired or distinct", *p));
      }
      policy = *p;
    }
    if (seeds["first"]) {
      absl::StatusOr<int64_t> f = Integer(seeds["first"], "seeds.first", 1, int64_t(1) << 40);
      if (!f.ok()) return f.status();
      first_seed = *f;
    }
  }
  absl::StatusOr<std::vector<std::pair<std::string, double>>> base =
      NumberMap(root["base"], "base");
  if (!base.ok()) return base.status();
  absl::StatusOr<std::vector<DesignPoint>> points = ExpandDesign(root["design"]);
  if (!points.ok()) return points.status();

  const int64_t total =
      static_cast<int64_t>(plan.scenarios.size() * points->size()) * plan.replicates;
  if (total > limits.max_jobs) {
    return Bad("design",
               absl::StrFormat("%d scenarios x %d points x %d replicates = %d jobs exceeds "
                               "the server's cap of %d jobs per sweep",
                               plan.scenarios.size(), points->size(), plan.replicates, total,
                               limits.max_jobs));
  }
  int64_t ordinal = 0;
  for (const std::string& scenario : plan.scenarios) {
    for (const DesignPoint& point : *points) {
      for (int r = 1; r <= plan.replicates; ++r, ++ordinal) {
        PlannedJob job;
        job.parameter = point.parameter;
        job.level = point.level;
        job.level_value = point.level_value;
        job.replicate = r;
        job.run.scenario = scenario;
        job.run.scale = *parsed_scale;
        job.run.model_spec = plan.model_spec;
        job.run.ore = plan.ore;
        job.run.seed =
            static_cast<uint64_t>(policy == "paired" ? first_seed + r - 1 : first_seed + ordinal);
        job.run.max_particles = limits.max_particles;
        for (const auto& [k, v] : *base) job.run.parameters[k] = v;
        for (const auto& [k, v] : point.values) job.run.parameters[k] = v;
        if (r == 1) {
          if (absl::Status s = dem::scenario::ValidateScenarioRun(job.run); !s.ok()) {
            // A fault the base has alone is the base's, not the first factor's.
            ScenarioRun base_only = job.run;
            base_only.parameters.clear();
            for (const auto& [k, v] : *base) base_only.parameters[k] = v;
            const bool base_fault = !dem::scenario::ValidateScenarioRun(base_only).ok();
            const std::string field = base_fault ? "base" : point.field;
            return Bad(plan.scenarios.size() > 1 ? field + " (" + scenario + ")" : field,
                       std::string(s.message()));
          }
        }
        job.job_key = Fnv1a64Hex(CanonicalJob(job.run));
        plan.jobs.push_back(std::move(job));
      }
    }
  }
  return plan;
}

absl::StatusOr<std::string> InlineOreFile(const std::string& yaml, const std::string& spec_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception&) {
    return yaml;  // PlanSweep reports the syntax error with its line
  }
  if (!root.IsMap() || !root["ore"] || !root["ore"].IsScalar()) return yaml;
  std::filesystem::path file = root["ore"].Scalar();
  if (file.is_relative() && !spec_dir.empty()) file = std::filesystem::path(spec_dir) / file;
  absl::StatusOr<dem::scenario::Ore> ore = dem::scenario::LoadOreFile(file.string());
  if (!ore.ok()) return Bad("ore", std::string(ore.status().message()));
  root["ore"] = YAML::Load(dem::scenario::OreYaml(*ore));
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

std::string OreSpecEntry(const dem::scenario::Ore& ore) {
  std::string out = "ore:\n";
  std::istringstream lines(dem::scenario::OreYaml(ore));
  for (std::string line; std::getline(lines, line);) out += "  " + line + "\n";
  return out;
}

std::string PaperPresetYaml(const std::string& scale, int replicates) {
  return absl::StrFormat(
      "# The paper's Table 2: five levels of each cutter parameter around its baseline,\n"
      "# one factor at a time, in %d replicates with paired seeds.\n"
      "name: paper Table 2 (%s)\n"
      "scenario: cutter\n"
      "scale: %s\n"
      "replicates: %d\n"
      "seeds: {policy: paired, first: 1}\n"
      "base: {aperture_mm: 60, velocity_cm_s: 45, cutter_angle_deg: 60, edge_angle_deg: 70, "
      "feed_t_h: 73}\n"
      "design:\n"
      "  kind: one_factor\n"
      "  factors:\n"
      "    aperture_mm: [15, 22.5, 30, 45, 60]\n"
      "    velocity_cm_s: [45, 60, 75, 90, 105]\n"
      "    cutter_angle_deg: [20, 30, 40, 50, 60]\n"
      "    edge_angle_deg: [1, 20, 35, 50, 70]\n"
      "    feed_t_h: [60, 73, 90, 105, 120]\n",
      replicates, scale, scale, replicates);
}

absl::StatusOr<std::string> PresetYaml(const std::string& preset, const std::string& scale,
                                       int replicates) {
  if (preset == "paper") return PaperPresetYaml(scale, replicates);
  return absl::NotFoundError(
      absl::StrFormat("--preset: unknown preset '%s' (known: paper)", preset));
}

}  // namespace crosscut
