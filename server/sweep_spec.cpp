#include "server/sweep_spec.h"

#include <algorithm>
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

using dem::YamlField;
using dem::YamlRange;
using dem::YamlReader;

// Ordered name -> value pairs of a YAML map of numbers (the parameters of `base` and of a
// list design's point); the names are checked against the scenario later.
// `skip` names keys that are not parameters (a list point's `scenario` and `model`).
absl::StatusOr<std::vector<std::pair<std::string, double>>> NumberMap(
    const YamlReader& reader, const YamlField& f, const std::vector<std::string>& skip = {}) {
  std::vector<std::pair<std::string, double>> out;
  if (!f.present()) return out;
  if (!f.node.IsMap()) return reader.MustBe(f.node, f.path, "a map of parameter: number");
  for (const auto& entry : f.node) {
    if (!entry.first.IsScalar()) {
      return reader.MustBe(entry.first, f.path + " key", "a plain parameter name");
    }
    const std::string key = entry.first.Scalar();
    if (std::find(skip.begin(), skip.end(), key) != skip.end()) continue;
    double v = 0.0;
    if (absl::Status s = reader.Number({entry.second, f.node, dem::YamlPath(f.path, key)},
                                       YamlRange::Finite(), &v, true);
        !s.ok()) {
      return s;
    }
    out.emplace_back(key, v);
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
  YAML::Node node;    // the point's node, for the line of its errors
  std::string scenario;  // a list point's own scenario; empty: every scenario of the sweep
  std::string model_spec;  // a list point's own model; empty: the sweep's `model:`
};

// The levels of `design.factors`, in the spec's order.
absl::StatusOr<std::vector<std::pair<std::string, std::vector<double>>>> FactorLevels(
    const YamlReader& reader, const YamlField& factors) {
  if (!factors.present() || !factors.node.IsMap() || factors.node.size() == 0) {
    if (!factors.present()) return reader.Missing(factors, "a map of parameter: [levels]");
    return reader.MustBe(factors.node, factors.path, "a map of parameter: [levels]");
  }
  std::vector<std::pair<std::string, std::vector<double>>> levels;
  for (const auto& entry : factors.node) {
    if (!entry.first.IsScalar()) {
      return reader.MustBe(entry.first, factors.path + " key", "a plain parameter name");
    }
    const std::string name = entry.first.Scalar();
    const YamlField list{entry.second, factors.node, dem::YamlPath(factors.path, name)};
    if (absl::Status s = reader.List(list, 1, SIZE_MAX, "a non-empty list of levels", true);
        !s.ok()) {
      return s;
    }
    std::vector<double> values(list.node.size());
    for (size_t k = 0; k < list.node.size(); ++k) {
      if (absl::Status s =
              reader.Number(YamlReader::Item(list, k), YamlRange::Finite(), &values[k], true);
          !s.ok()) {
        return s;
      }
    }
    levels.emplace_back(name, values);
  }
  return levels;
}

absl::StatusOr<std::vector<DesignPoint>> ExpandDesign(const YamlReader& reader,
                                                      const YamlField& design,
                                                      const YAML::Node& base) {
  std::vector<DesignPoint> points;
  if (!design.present()) {
    points.push_back({"baseline", "base", std::nullopt, {}, "base", base});
    return points;
  }
  if (absl::Status s = reader.Keys(design.node, design.path, {"kind", "factors", "points"});
      !s.ok()) {
    return s;
  }
  std::string kind = "one_factor";
  if (absl::Status s = reader.Choice(YamlReader::Get(design.node, design.path, "kind"),
                                     {"one_factor", "full_factorial", "list"}, &kind, false);
      !s.ok()) {
    return s;
  }
  if (kind == "list") {
    const YamlField list = YamlReader::Get(design.node, design.path, "points");
    if (absl::Status s = reader.List(
            list, 1, SIZE_MAX, "a non-empty list of points (maps of parameter: number)", true);
        !s.ok()) {
      return s;
    }
    for (size_t k = 0; k < list.node.size(); ++k) {
      const YamlField item = YamlReader::Item(list, k);
      absl::StatusOr<std::vector<std::pair<std::string, double>>> values =
          NumberMap(reader, item, {"scenario", "model"});
      if (!values.ok()) return values.status();
      // A point may name the one scenario it runs in (a comparison's conditions differ
      // from scenario to scenario), which must be among the sweep's, and a model of its
      // own (a diagnosis's signature runs one condition under several models).
      std::string scenario, model;
      if (item.node.IsMap()) {
        if (absl::Status s = reader.Text(YamlReader::Get(item.node, item.path, "scenario"),
                                         &scenario, false);
            !s.ok()) {
          return s;
        }
        const YamlField model_field = YamlReader::Get(item.node, item.path, "model");
        if (absl::Status s = reader.Text(model_field, &model, false); !s.ok()) return s;
        if (model_field.present()) {
          absl::StatusOr<dem::ModelSpec> m = dem::scenario::ParseModelOrName(model);
          if (!m.ok()) {
            return reader.Error(model_field.node,
                                absl::StrFormat("%s.%s", item.path, m.status().message()));
          }
        }
      }
      std::string level = values->empty() ? "defaults" : Point(*values);
      if (!model.empty()) level += " model=" + model;
      points.push_back(
          {"design", level, std::nullopt, *values, item.path, item.node, scenario, model});
    }
    return points;
  }
  const YamlField factors = YamlReader::Get(design.node, design.path, "factors");
  absl::StatusOr<std::vector<std::pair<std::string, std::vector<double>>>> found =
      FactorLevels(reader, factors);
  if (!found.ok()) return found.status();
  const std::vector<std::pair<std::string, std::vector<double>>>& levels = *found;
  if (kind == "one_factor") {
    for (const auto& [name, values] : levels) {
      const YAML::Node& const_factors = factors.node;
      for (size_t k = 0; k < values.size(); ++k) {
        points.push_back({name,
                          Level(values[k]),
                          values[k],
                          {{name, values[k]}},
                          absl::StrFormat("design.factors.%s[%d]", name, k),
                          const_factors[name][k]});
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
    points.push_back(
        {"design", Point(values), std::nullopt, values, "design.factors", factors.node});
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
absl::Status ParseModelAndOre(const YamlReader& reader, const YAML::Node& root, SweepPlan& plan) {
  const YamlField model = YamlReader::Get(root, "", "model");
  if (absl::Status s = reader.Text(model, &plan.model_spec, false); !s.ok()) return s;
  if (model.present()) {
    // The parser's messages begin with "model: " themselves.
    if (absl::StatusOr<dem::ModelSpec> m = dem::scenario::ParseModelOrName(plan.model_spec);
        !m.ok()) {
      return reader.Error(model.node, std::string(m.status().message()));
    }
  }
  const YamlField ore = YamlReader::Get(root, "", "ore");
  if (!ore.present()) return absl::OkStatus();
  if (ore.node.IsScalar()) {
    return reader.MustBe(ore.node, ore.path,
                         "the ore's map (docs/ores.md): a file name the server cannot read; "
                         "submit the spec with crosscut submit or run, which put the file's "
                         "ore in its place");
  }
  absl::StatusOr<dem::scenario::Ore> parsed =
      dem::scenario::ParseOreNode(ore.node, reader, ore.path);
  if (!parsed.ok()) return parsed.status();
  plan.ore = *parsed;
  return absl::OkStatus();
}

// `scenario:`, one name or a list of them that share the design (the three lab tests of a
// calibration).
absl::Status ParseScenarios(const YamlReader& reader, const YAML::Node& root, SweepPlan& plan) {
  const YamlField f = YamlReader::Get(root, "", "scenario");
  const std::vector<std::string>& known = dem::scenario::ScenarioNames();
  if (!f.present()) return reader.Missing(f, "one of " + dem::JoinNames(known));
  std::vector<YamlField> items = {f};
  if (f.node.IsSequence()) {
    if (absl::Status s =
            reader.List(f, 1, SIZE_MAX, "a scenario or a non-empty list of them", true);
        !s.ok()) {
      return s;
    }
    items.clear();
    for (size_t k = 0; k < f.node.size(); ++k) items.push_back(YamlReader::Item(f, k));
  }
  for (const YamlField& item : items) {
    std::string name;
    if (absl::Status s = reader.Text(item, &name, true); !s.ok()) return s;
    if (!dem::scenario::ScenarioParameters(name).ok()) {
      return reader.MustBe(item.node, item.path, "one of " + dem::JoinNames(known),
                           dem::ClosestName(name, known));
    }
    plan.scenarios.push_back(name);
    plan.scenario += (plan.scenario.empty() ? "" : ",") + name;
  }
  return absl::OkStatus();
}

struct SeedPolicy {
  std::string policy = "paired";
  int64_t first = 1;
};

// The spec's top-level fields other than base and design.
absl::StatusOr<SeedPolicy> ParseHeader(const YamlReader& reader, const YAML::Node& root,
                                       SweepPlan& plan, dem::scenario::Scale* scale) {
  using dem::scenario::Scale;
  if (absl::Status s = ParseScenarios(reader, root, plan); !s.ok()) return s;
  plan.name = plan.scenario + " sweep";
  if (absl::Status s = reader.Text(YamlReader::Get(root, "", "name"), &plan.name, false); !s.ok()) {
    return s;
  }
  plan.scale_name = "smoke";
  if (absl::Status s = reader.Choice(YamlReader::Get(root, "", "scale"),
                                     dem::scenario::ScaleNames(), &plan.scale_name, false);
      !s.ok()) {
    return s;
  }
  *scale = *dem::scenario::ParseScale(plan.scale_name);
  if (absl::Status s = ParseModelAndOre(reader, root, plan); !s.ok()) return s;
  int64_t replicates = plan.replicates;
  if (absl::Status s =
          reader.Integer(YamlReader::Get(root, "", "replicates"), 1, 100, &replicates, false);
      !s.ok()) {
    return s;
  }
  plan.replicates = static_cast<int>(replicates);
  // Paired seeds: replicate k runs with seed first + k - 1 at every level, so the
  // difference between two levels is not seed noise. Distinct: every job its own seed.
  SeedPolicy seeds;
  const YamlField f = YamlReader::Get(root, "", "seeds");
  if (!f.present()) return seeds;
  if (absl::Status s = reader.Keys(f.node, f.path, {"policy", "first"}); !s.ok()) return s;
  if (absl::Status s = reader.Choice(YamlReader::Get(f.node, f.path, "policy"),
                                     {"paired", "distinct"}, &seeds.policy, false);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = reader.Integer(YamlReader::Get(f.node, f.path, "first"), 1, int64_t(1) << 40,
                                      &seeds.first, false);
      !s.ok()) {
    return s;
  }
  return seeds;
}

// Every map and list of `node` in flow style ({...}, [...]): one line.
void FlowStyle(YAML::Node node) {
  if (!node.IsMap() && !node.IsSequence()) return;
  node.SetStyle(YAML::EmitterStyle::Flow);
  for (auto it = node.begin(); it != node.end(); ++it) FlowStyle(node.IsMap() ? it->second : *it);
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

absl::StatusOr<SweepPlan> PlanSweep(const std::string& yaml, const SweepLimits& limits,
                                    const std::string& source) {
  const YamlReader reader(source);
  absl::StatusOr<YAML::Node> loaded = reader.Load(yaml);
  if (!loaded.ok()) return loaded.status();
  const YAML::Node root = *loaded;
  if (!root.IsDefined() || root.IsNull()) {
    // An empty document has no node to take a line from.
    return absl::InvalidArgumentError(
        absl::StrFormat("%s:1: (top): required (a map with at least 'scenario')", source));
  }
  if (absl::Status s = reader.Keys(
          root, "",
          {"name", "scenario", "scale", "model", "ore", "replicates", "seeds", "base", "design"});
      !s.ok()) {
    return s;
  }
  SweepPlan plan;
  dem::scenario::Scale scale = dem::scenario::Scale::kSmoke;
  absl::StatusOr<SeedPolicy> seeds = ParseHeader(reader, root, plan, &scale);
  if (!seeds.ok()) return seeds.status();
  const std::string policy = seeds->policy;
  const int64_t first_seed = seeds->first;
  const YamlField base_field = YamlReader::Get(root, "", "base");
  absl::StatusOr<std::vector<std::pair<std::string, double>>> base = NumberMap(reader, base_field);
  if (!base.ok()) return base.status();
  const YAML::Node base_node = base_field.present() ? base_field.node : root;
  const YamlField design = YamlReader::Get(root, "", "design");
  absl::StatusOr<std::vector<DesignPoint>> points = ExpandDesign(reader, design, base_node);
  if (!points.ok()) return points.status();

  int64_t runs = 0;
  for (const DesignPoint& point : *points) {
    if (point.scenario.empty()) {
      runs += static_cast<int64_t>(plan.scenarios.size());
      continue;
    }
    if (std::find(plan.scenarios.begin(), plan.scenarios.end(), point.scenario) ==
        plan.scenarios.end()) {
      return reader.MustBe(point.node["scenario"], point.field + ".scenario",
                           "one of the sweep's scenarios: " + plan.scenario,
                           dem::ClosestName(point.scenario, plan.scenarios));
    }
    ++runs;
  }
  const int64_t total = runs * plan.replicates;
  if (total > limits.max_jobs) {
    return reader.Error(design.present() ? design.node : root,
                        absl::StrFormat("design: %d runs of %d points in %d scenarios x %d "
                                        "replicates = %d jobs exceeds the server's cap of %d "
                                        "jobs per sweep",
                                        runs, points->size(), plan.scenarios.size(),
                                        plan.replicates, total, limits.max_jobs));
  }
  int64_t ordinal = 0;
  for (const std::string& scenario : plan.scenarios) {
    for (const DesignPoint& point : *points) {
      if (!point.scenario.empty() && point.scenario != scenario) continue;
      for (int r = 1; r <= plan.replicates; ++r, ++ordinal) {
        PlannedJob job;
        job.parameter = point.parameter;
        job.level = point.level;
        job.level_value = point.level_value;
        job.replicate = r;
        job.run.scenario = scenario;
        job.run.scale = scale;
        job.run.model_spec = point.model_spec.empty() ? plan.model_spec : point.model_spec;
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
            return reader.Error(
                base_fault ? base_node : point.node,
                absl::StrFormat("%s: %s",
                                plan.scenarios.size() > 1 ? field + " (" + scenario + ")" : field,
                                s.message()));
          }
        }
        job.job_key = Fnv1a64Hex(CanonicalJob(job.run));
        plan.jobs.push_back(std::move(job));
      }
    }
  }
  return plan;
}

absl::StatusOr<std::string> InlineOreFile(const std::string& yaml, const std::string& spec_dir,
                                          const std::string& source) {
  const YamlReader reader(source);
  absl::StatusOr<YAML::Node> loaded = reader.Load(yaml);
  if (!loaded.ok()) return yaml;  // PlanSweep reports the syntax error with its line
  const YAML::Node& root = *loaded;
  if (!root.IsMap() || !root["ore"] || !root["ore"].IsScalar()) return yaml;
  const YAML::Node name = root["ore"];
  std::filesystem::path file = name.Scalar();
  if (file.is_relative() && !spec_dir.empty()) file = std::filesystem::path(spec_dir) / file;
  absl::StatusOr<dem::scenario::Ore> ore = dem::scenario::LoadOreFile(file.string());
  if (!ore.ok() && absl::IsNotFound(ore.status())) {
    return reader.MustBe(name, "ore",
                         "a readable ore file: " + std::string(ore.status().message()));
  }
  if (!ore.ok()) return ore.status();  // it names the ore file, its line and its field
  // The ore's map, in flow style, takes the place of the file name on its line (and of the
  // rest of that line), so every line of the spec keeps its number for PlanSweep's errors.
  YAML::Node map = YAML::Load(dem::scenario::OreYaml(*ore));
  FlowStyle(map);
  YAML::Emitter flow;
  flow << map;
  const size_t begin = static_cast<size_t>(name.Mark().pos);
  size_t end = std::min(yaml.find('\n', begin), yaml.size());
  // A plain file name is replaced alone (a comment after it stays); a quoted one to the end
  // of its line, which in a one-line flow spec would cut the spec: that is emitted anew.
  if (yaml.compare(begin, name.Scalar().size(), name.Scalar()) == 0) {
    end = begin + name.Scalar().size();
  } else if (root.Style() == YAML::EmitterStyle::Flow) {
    YAML::Node copy = YAML::Clone(root);
    copy["ore"] = map;
    YAML::Emitter out;
    out << copy;
    return std::string(out.c_str()) + "\n";
  }
  return yaml.substr(0, begin) + flow.c_str() + yaml.substr(end);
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
