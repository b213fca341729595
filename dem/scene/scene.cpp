#include "dem/scene/scene.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <unordered_map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "dem/io/particle_output.h"
#include "dem/io/yaml_reader.h"
#include "dem/model_spec.h"
#include "fmt/format.h"
#include "spdlog/spdlog.h"

namespace dem {
namespace {

namespace fs = std::filesystem;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int64_t kMaxParticles = 20'000'000;
constexpr int64_t kMaxSeriesRows = 1'000'000;

// The scene reads through the shared YAML field reader (dem/io/yaml_reader.h); these
// short names keep the parser below readable.
std::string Num(double v) { return YamlNumber(v); }
using Range = YamlRange;
Range Closed(double lo, double hi, std::string unit) {
  return Range::Closed(lo, hi, std::move(unit));
}
Range OpenLow(double lo, double hi, std::string unit) {
  return Range::OpenLow(lo, hi, std::move(unit));
}

const Range kCoordinate = Closed(-1e6, 1e6, "m");
const Range kVelocity = Closed(-100, 100, "m/s");
const Range kStartTime = Closed(0, 1e6, "s");

std::string Join(const std::string& prefix, const std::string& key) {
  return YamlPath(prefix, key);
}
std::string Index(const std::string& prefix, size_t k) { return YamlIndex(prefix, k); }

using Field = YamlField;
Field Get(const YAML::Node& map, const std::string& prefix, const std::string& key) {
  return YamlReader::Get(map, prefix, key);
}

struct SizeClass {
  double diameter = 0.0;
  double mass_fraction = 0.0;
};

// A random pack as read, before its particles are placed.
struct RandomPack {
  Vec3 lo, hi;                   // the box, m
  std::vector<SizeClass> sizes;  // by descending diameter
  std::vector<int64_t> counts;   // particles per size class
  int64_t total = 0;
  int64_t seed = 0;
  int64_t max_attempts = 10000;
};

// Uniform double in [0, 1) from the top 53 bits: the same on every platform.
double Uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

class SceneParser {
 public:
  SceneParser(std::string source, std::string base_dir)
      : source_(std::move(source)), base_dir_(std::move(base_dir)), reader_(source_) {}

  absl::StatusOr<Scene> Parse(const std::string& text);

 private:
  // The field readers are the shared reader's; the parse functions below keep calling
  // them by these names.
  absl::Status Error(const YAML::Node& at, const std::string& message) const {
    return reader_.Error(at, message);
  }
  absl::Status MustBe(const YAML::Node& at, const std::string& path, const std::string& rule,
                      const std::string& closest = "") const {
    return reader_.MustBe(at, path, rule, closest);
  }
  absl::Status Missing(const Field& f, const std::string& what) const {
    return reader_.Missing(f, what);
  }
  absl::Status Keys(const YAML::Node& n, const std::string& path,
                    const std::vector<std::string>& allowed) const {
    return reader_.Keys(n, path, allowed);
  }
  absl::Status Number(const Field& f, const Range& range, double* out, bool required) const {
    return reader_.Number(f, range, out, required);
  }
  // A list item's number: required, since the item is there.
  absl::Status NumberNode(const YAML::Node& n, const std::string& path, const Range& range,
                          double* out) const {
    return reader_.Number({n, n, path}, range, out, true);
  }
  absl::Status Integer(const Field& f, int64_t lo, int64_t hi, int64_t* out, bool required) const {
    return reader_.Integer(f, lo, hi, out, required);
  }
  absl::Status Boolean(const Field& f, bool* out) const { return reader_.Boolean(f, out); }
  absl::Status String(const Field& f, std::string* out, bool required) const {
    return reader_.Text(f, out, required);
  }
  absl::Status Choice(const Field& f, const std::vector<std::string>& allowed,
                      std::string* out) const {
    return reader_.Choice(f, allowed, out, true);
  }
  absl::Status Vector(const Field& f, const Range& range, Vec3* out, bool required,
                      bool nonzero = false) const;
  absl::Status MaterialName(const Field& f, int* out) const;

  absl::Status ParseMaterials(const Field& f);
  absl::Status ParseModel(const Field& f);
  absl::Status ParseInteractions(const Field& f);
  absl::Status ParseTimeStep(const Field& f);
  absl::Status ParseDomain(const Field& f);
  absl::Status ParseWalls(const Field& f);
  absl::Status ParseWall(const YAML::Node& n, const std::string& path, size_t index);
  absl::Status ParseMotion(const Field& f, Motion* motion);
  absl::Status ParseParticles(const Field& f);
  absl::Status ParseGroup(const YAML::Node& n, const std::string& path);
  absl::Status ParseRandomPack(const Field& f, const ParticleInit& base, int size_group_base);
  absl::Status ParsePackSizes(const Field& sizes_field, int size_group_base,
                              std::vector<SizeClass>* out);
  absl::Status CountPack(const Field& mass_field, int64_t count, double mass, int material,
                         RandomPack* pack);
  absl::Status PlaceRandomPack(const Field& f, const RandomPack& pack, const ParticleInit& base,
                               int size_group_base);
  absl::Status ParseOutput(const Field& f);

  std::string source_, base_dir_;
  YamlReader reader_;
  Scene scene_;
  std::vector<std::string> material_names_;
};

absl::Status SceneParser::Vector(const Field& f, const Range& range, Vec3* out, bool required,
                                 bool nonzero) const {
  if (!f.present()) {
    return required ? Missing(f, "[x, y, z], each " + range.NumberRule()) : absl::OkStatus();
  }
  if (!f.node.IsSequence() || f.node.size() != 3) {
    return MustBe(f.node, f.path, "[x, y, z], each " + range.NumberRule());
  }
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    if (absl::Status s = NumberNode(f.node[k], Index(f.path, k), range, &v[k]); !s.ok()) return s;
  }
  if (nonzero && !(v.norm() > 0.0)) {
    return MustBe(f.node, f.path, "a non-zero vector");
  }
  *out = v;
  return absl::OkStatus();
}

absl::Status SceneParser::MaterialName(const Field& f, int* out) const {
  if (!f.present()) {
    *out = 0;  // the first material
    return absl::OkStatus();
  }
  const std::string rule = "a material of the scene (" + JoinNames(material_names_) + ")";
  if (!f.node.IsScalar()) return MustBe(f.node, f.path, rule);
  const std::string& name = f.node.Scalar();
  for (size_t k = 0; k < material_names_.size(); ++k) {
    if (material_names_[k] == name) {
      *out = static_cast<int>(k);
      return absl::OkStatus();
    }
  }
  return MustBe(f.node, f.path, rule, ClosestName(name, material_names_));
}

absl::Status SceneParser::ParseMaterials(const Field& f) {
  if (!f.present()) return Missing(f, "a map of material name to properties");
  if (!f.node.IsMap() || f.node.size() == 0) {
    return MustBe(f.node, f.path,
                  "a map of material name to "
                  "{density, youngs_modulus, poisson_ratio}");
  }
  std::set<std::string> seen;
  for (auto it = f.node.begin(); it != f.node.end(); ++it) {
    const YAML::Node key = it->first;
    const YAML::Node value = it->second;
    if (!key.IsScalar() || key.Scalar().empty()) {
      return MustBe(key, "materials key", "a plain material name");
    }
    const std::string name = key.Scalar();
    const std::string path = "materials." + name;
    if (!seen.insert(name).second) return Error(key, path + ": material given twice");
    if (material_names_.size() >= 256) return Error(key, "materials: at most 256 materials");
    Material m;
    m.name = name;
    if (value.IsDefined() && !value.IsNull()) {
      // Beside the three every material has, the properties catalogued effects declare.
      std::vector<std::string> keys = {"density", "youngs_modulus", "poisson_ratio"};
      const std::vector<MaterialProperty> declared = DeclaredMaterialProperties();
      for (const MaterialProperty& p : declared) keys.push_back(p.name);
      if (absl::Status s = Keys(value, path, keys); !s.ok()) return s;
      for (const MaterialProperty& p : declared) {
        const Field field = Get(value, path, p.name);
        if (!field.present()) continue;
        double v = p.default_value;
        if (absl::Status s = Number(field, Closed(p.min, p.max, p.unit), &v, true); !s.ok())
          return s;
        m.properties[p.name] = v;
      }
      if (absl::Status s =
              Number(Get(value, path, "density"), OpenLow(0, 1e5, "kg/m^3"), &m.density, false);
          !s.ok()) {
        return s;
      }
      if (absl::Status s = Number(Get(value, path, "youngs_modulus"), OpenLow(0, 1e13, "Pa"),
                                  &m.youngs_modulus, false);
          !s.ok()) {
        return s;
      }
      if (absl::Status s = Number(Get(value, path, "poisson_ratio"), {0, 0.5, false, true, ""},
                                  &m.poisson_ratio, false);
          !s.ok()) {
        return s;
      }
    }
    material_names_.push_back(name);
    scene_.config.materials.push_back(m);
  }
  return absl::OkStatus();
}

absl::Status SceneParser::ParseModel(const Field& f) {
  std::string text;
  if (absl::Status s = String(f, &text, true); !s.ok()) return s;
  absl::StatusOr<ModelSpec> spec = ParseModelSpec(text);
  if (!spec.ok()) return Error(f.node, std::string(spec.status().message()));
  scene_.config.model = std::move(*spec);
  return absl::OkStatus();
}

absl::Status SceneParser::ParseInteractions(const Field& f) {
  if (!f.present() || f.node.IsNull()) return absl::OkStatus();
  if (!f.node.IsSequence()) {
    return MustBe(f.node, f.path, "a list of {between: [a, b], set: {parameter: value}}");
  }
  std::set<std::tuple<int, int, std::string>> given;
  for (size_t i = 0; i < f.node.size(); ++i) {
    const YAML::Node item = f.node[i];
    const std::string path = Index("interactions", i);
    if (absl::Status s = Keys(item, path, {"between", "set"}); !s.ok()) return s;
    const Field between = Get(item, path, "between");
    if (!between.present()) return Missing(between, "[material, material]");
    if (!between.node.IsSequence() || between.node.size() != 2) {
      return MustBe(between.node, between.path, "[material, material]");
    }
    int a = 0, b = 0;
    for (int k = 0; k < 2; ++k) {
      const Field name{between.node[k], between.node, Index(between.path, k)};
      if (absl::Status s = MaterialName(name, k == 0 ? &a : &b); !s.ok()) return s;
    }
    const Field set = Get(item, path, "set");
    if (!set.present()) return Missing(set, "{parameter: value, ...}");
    if (!set.node.IsMap() || set.node.size() == 0) {
      return MustBe(set.node, set.path, "a map of parameter: value");
    }
    for (auto it = set.node.begin(); it != set.node.end(); ++it) {
      const YAML::Node key = it->first;
      const YAML::Node value = it->second;
      if (!key.IsScalar()) return MustBe(key, set.path + " key", "a plain parameter name");
      const std::string name = key.Scalar();
      const std::string where = Join(set.path, name);
      absl::StatusOr<std::pair<EffectUse*, int>> found = FindModelParam(scene_.config.model, name);
      if (!found.ok()) return Error(key, absl::StrCat(where, ": ", found.status().message()));
      const ParamSpec& spec = found->first->info().params[found->second];
      const std::string qualified = found->first->info().name + "." + spec.name;
      if (!spec.per_pair) {
        return Error(key, absl::StrFormat("%s: parameter %s is global to the model, not per "
                                          "interaction pair; set it in `model`",
                                          where, qualified));
      }
      if (!given.insert({std::min(a, b), std::max(a, b), qualified}).second) {
        return Error(key, absl::StrFormat("%s: %s is set twice for %s-%s", where, qualified,
                                          material_names_[a], material_names_[b]));
      }
      double v = 0.0;
      if (!spec.choices.empty()) {
        const Field choice{value, set.node, where};
        std::string picked;
        if (absl::Status s = Choice(choice, spec.choices, &picked); !s.ok()) return s;
        v = static_cast<double>(std::find(spec.choices.begin(), spec.choices.end(), picked) -
                                spec.choices.begin());
      } else {
        const Range range = Closed(spec.min, spec.max, spec.unit == "-" ? "" : spec.unit);
        if (absl::Status s = NumberNode(value, where, range, &v); !s.ok()) return s;
      }
      scene_.config.overrides.push_back({a, b, name, v});
    }
  }
  return absl::OkStatus();
}

absl::Status SceneParser::ParseTimeStep(const Field& f) {
  if (!f.present()) return absl::OkStatus();
  SimulationConfig& c = scene_.config;
  const Range value_range = Closed(0, 1, "s");
  if (f.node.IsScalar()) return Number(f, value_range, &c.time_step, false);
  if (absl::Status s = Keys(f.node, f.path, {"value", "steps_per_resolved_time", "force"});
      !s.ok()) {
    return s;
  }
  if (absl::Status s = Number(Get(f.node, f.path, "value"), value_range, &c.time_step, false);
      !s.ok()) {
    return s;
  }
  int64_t n = c.steps_per_resolved_time;
  if (absl::Status s = Integer(Get(f.node, f.path, "steps_per_resolved_time"),
                               kMinStepsPerResolvedTime, 1'000'000, &n, false);
      !s.ok()) {
    return s;
  }
  c.steps_per_resolved_time = static_cast<int>(n);
  return Boolean(Get(f.node, f.path, "force"), &c.force_time_step);
}

absl::Status SceneParser::ParseDomain(const Field& f) {
  if (!f.present() || f.node.IsNull()) return absl::OkStatus();
  if (absl::Status s = Keys(f.node, f.path, {"min", "max"}); !s.ok()) return s;
  Vec3 lo, hi;
  if (absl::Status s = Vector(Get(f.node, f.path, "min"), kCoordinate, &lo, true); !s.ok())
    return s;
  const Field max = Get(f.node, f.path, "max");
  if (absl::Status s = Vector(max, kCoordinate, &hi, true); !s.ok()) return s;
  for (int k = 0; k < 3; ++k) {
    if (!(hi[k] > lo[k])) {
      return Error(max.node, absl::StrFormat("%s[%d]=%s must be > domain.min[%d]=%s", max.path, k,
                                             Num(hi[k]), k, Num(lo[k])));
    }
  }
  scene_.config.domain = std::make_pair(lo, hi);
  return absl::OkStatus();
}

absl::Status SceneParser::ParseMotion(const Field& f, Motion* motion) {
  if (!f.node.IsMap()) {
    return MustBe(f.node, f.path, "a map with `type` translation, rotation or lift");
  }
  std::string type;
  if (absl::Status s =
          Choice(Get(f.node, f.path, "type"), {"translation", "rotation", "lift"}, &type);
      !s.ok()) {
    return s;
  }
  Motion m;
  const Range speed_range = Closed(0, 100, "m/s");
  const Range acceleration_range = Closed(0, 1e4, "m/s^2");
  const Range distance_range = OpenLow(0, kInf, "m");
  const std::string& p = f.path;
  const YAML::Node& n = f.node;
  absl::Status s;
  if (type == "translation") {
    if (s = Keys(n, p,
                 {"type", "direction", "speed", "acceleration", "deceleration", "distance",
                  "passes", "dwell", "start_time"});
        !s.ok()) {
      return s;
    }
    m.kind = Motion::Kind::kTranslation;
    if (s = Vector(Get(n, p, "direction"), Closed(-1e6, 1e6, ""), &m.direction, true, true);
        !s.ok())
      return s;
    m.direction.normalize();
    if (s = Number(Get(n, p, "speed"), speed_range, &m.speed, true); !s.ok()) return s;
    if (s = Number(Get(n, p, "acceleration"), acceleration_range, &m.acceleration, false); !s.ok())
      return s;
    if (s = Number(Get(n, p, "deceleration"), acceleration_range, &m.deceleration, false); !s.ok())
      return s;
    if (s = Number(Get(n, p, "distance"), distance_range, &m.distance, false); !s.ok()) return s;
    int64_t passes = 1;
    if (s = Integer(Get(n, p, "passes"), 1, 1000, &passes, false); !s.ok()) return s;
    m.passes = static_cast<int>(passes);
    if (s = Number(Get(n, p, "dwell"), Closed(0, 1e6, "s"), &m.dwell, false); !s.ok()) return s;
    if (m.passes > 1 && !std::isfinite(m.distance)) {
      return MustBe(n["passes"], p + ".passes",
                    "1 unless " + p +
                        ".distance is finite: a shuttle turns back at the end of "
                        "each pass");
    }
  } else if (type == "rotation") {
    if (s = Keys(n, p,
                 {"type", "axis_point", "axis_direction", "angular_speed", "angle", "start_time"});
        !s.ok()) {
      return s;
    }
    m.kind = Motion::Kind::kRotation;
    if (s = Vector(Get(n, p, "axis_point"), kCoordinate, &m.axis_point, true); !s.ok()) return s;
    if (s = Vector(Get(n, p, "axis_direction"), Closed(-1e6, 1e6, ""), &m.axis_direction, true,
                   true);
        !s.ok()) {
      return s;
    }
    m.axis_direction.normalize();
    if (s = Number(Get(n, p, "angular_speed"), Closed(0, 1000, "rad/s"), &m.angular_speed, true);
        !s.ok()) {
      return s;
    }
    if (s = Number(Get(n, p, "angle"), OpenLow(0, kInf, "rad"), &m.angle, false); !s.ok()) return s;
  } else {  // lift: translation along +z at constant speed
    if (s = Keys(n, p, {"type", "speed", "distance", "start_time"}); !s.ok()) return s;
    m.kind = Motion::Kind::kTranslation;
    m.direction = Vec3::UnitZ();
    if (s = Number(Get(n, p, "speed"), speed_range, &m.speed, true); !s.ok()) return s;
    if (s = Number(Get(n, p, "distance"), distance_range, &m.distance, false); !s.ok()) return s;
  }
  if (s = Number(Get(n, p, "start_time"), kStartTime, &m.start_time, false); !s.ok()) return s;
  *motion = m;
  return absl::OkStatus();
}

absl::Status SceneParser::ParseWall(const YAML::Node& n, const std::string& path, size_t index) {
  if (!n.IsMap()) {
    return MustBe(n, path, "a map with `type` plane, rectangle, box, cylinder or stl");
  }
  std::string type;
  if (absl::Status s =
          Choice(Get(n, path, "type"), {"plane", "rectangle", "box", "cylinder", "stl"}, &type);
      !s.ok()) {
    return s;
  }
  std::vector<std::string> keys = {"type", "name", "material", "surface_velocity", "remove_at"};
  if (type != "plane") keys.push_back("motion");
  if (type == "plane") keys.insert(keys.end(), {"point", "normal"});
  if (type == "rectangle") keys.insert(keys.end(), {"origin", "u", "v", "divisions"});
  if (type == "box") keys.insert(keys.end(), {"min", "max", "open_top"});
  if (type == "cylinder") keys.insert(keys.end(), {"base_centre", "radius", "height", "segments"});
  if (type == "stl") keys.insert(keys.end(), {"file", "scale"});
  if (absl::Status s = Keys(n, path, keys); !s.ok()) {
    if (type == "plane" && n["motion"].IsDefined()) {
      return Error(n["motion"], absl::StrFormat("%s.motion: plane walls are static; use a "
                                                "rectangle or box to move a wall",
                                                path));
    }
    return s;
  }
  std::string name = absl::StrFormat("wall%d", index);
  if (absl::Status s = String(Get(n, path, "name"), &name, false); !s.ok()) return s;
  for (const Wall& w : scene_.config.walls) {
    if (w.name == name) {
      return Error(
          n, absl::StrFormat("%s.name=%s must be unique: another wall has this name", path, name));
    }
  }
  int material = 0;
  if (absl::Status s = MaterialName(Get(n, path, "material"), &material); !s.ok()) return s;

  absl::Status s;
  Wall wall;
  if (type == "plane") {
    Vec3 point, normal;
    if (s = Vector(Get(n, path, "point"), kCoordinate, &point, true); !s.ok()) return s;
    if (s = Vector(Get(n, path, "normal"), Closed(-1e6, 1e6, ""), &normal, true, true); !s.ok())
      return s;
    wall = MakePlane(name, point, normal, material);
  } else if (type == "rectangle") {
    Vec3 origin, u, v;
    if (s = Vector(Get(n, path, "origin"), kCoordinate, &origin, true); !s.ok()) return s;
    if (s = Vector(Get(n, path, "u"), kCoordinate, &u, true, true); !s.ok()) return s;
    const Field vf = Get(n, path, "v");
    if (s = Vector(vf, kCoordinate, &v, true, true); !s.ok()) return s;
    if (!(u.cross(v).norm() > 1e-9 * u.norm() * v.norm())) {
      return MustBe(vf.node, vf.path, "a side not parallel to " + path + ".u");
    }
    int64_t divisions[2] = {1, 1};
    const Field df = Get(n, path, "divisions");
    if (df.present()) {
      if (!df.node.IsSequence() || df.node.size() != 2) {
        return MustBe(df.node, df.path, "[n_u, n_v] (2 whole numbers in [1, 1000])");
      }
      for (int k = 0; k < 2; ++k) {
        if (s = Integer({df.node[k], df.node, Index(df.path, k)}, 1, 1000, &divisions[k], true);
            !s.ok()) {
          return s;
        }
      }
    }
    wall = MakeRectangle(name, origin, u, v, material, static_cast<int>(divisions[0]),
                         static_cast<int>(divisions[1]));
  } else if (type == "box") {
    Vec3 lo, hi;
    bool open_top = false;
    if (s = Vector(Get(n, path, "min"), kCoordinate, &lo, true); !s.ok()) return s;
    const Field max = Get(n, path, "max");
    if (s = Vector(max, kCoordinate, &hi, true); !s.ok()) return s;
    for (int k = 0; k < 3; ++k) {
      if (!(hi[k] > lo[k])) {
        return Error(max.node, absl::StrFormat("%s[%d]=%s must be > %s.min[%d]=%s", max.path, k,
                                               Num(hi[k]), path, k, Num(lo[k])));
      }
    }
    if (s = Boolean(Get(n, path, "open_top"), &open_top); !s.ok()) return s;
    wall = MakeBox(name, lo, hi, material, open_top);
  } else if (type == "cylinder") {
    Vec3 base;
    double radius = 0.0, height = 0.0;
    int64_t segments = 32;
    if (s = Vector(Get(n, path, "base_centre"), kCoordinate, &base, true); !s.ok()) return s;
    if (s = Number(Get(n, path, "radius"), OpenLow(0, 1e3, "m"), &radius, true); !s.ok()) return s;
    if (s = Number(Get(n, path, "height"), OpenLow(0, 1e3, "m"), &height, true); !s.ok()) return s;
    if (s = Integer(Get(n, path, "segments"), 3, 100000, &segments, false); !s.ok()) return s;
    wall = MakeCylinder(name, base, radius, height, static_cast<int>(segments), material);
  } else {  // stl
    std::string file;
    double scale = 1.0;
    const Field ff = Get(n, path, "file");
    if (s = String(ff, &file, true); !s.ok()) return s;
    if (s = Number(Get(n, path, "scale"), OpenLow(0, 1e3, ""), &scale, false); !s.ok()) return s;
    fs::path full(file);
    if (full.is_relative() && !base_dir_.empty()) full = fs::path(base_dir_) / full;
    absl::StatusOr<Wall> loaded = LoadStl(full.string(), name, material, scale);
    if (!loaded.ok()) {
      return MustBe(ff.node, ff.path,
                    "a readable STL file: " + std::string(loaded.status().message()));
    }
    wall = std::move(*loaded);
  }
  if (s = Vector(Get(n, path, "surface_velocity"), kVelocity, &wall.surface_velocity, false);
      !s.ok()) {
    return s;
  }
  const Field motion = Get(n, path, "motion");
  if (motion.present()) {
    if (s = ParseMotion(motion, &wall.motion); !s.ok()) return s;
  }
  if (s = Number(Get(n, path, "remove_at"), Closed(0, kInf, "s"), &wall.remove_at, false);
      !s.ok()) {
    return s;
  }
  scene_.config.walls.push_back(std::move(wall));
  return absl::OkStatus();
}

absl::Status SceneParser::ParseWalls(const Field& f) {
  if (!f.present() || f.node.IsNull()) return absl::OkStatus();
  if (!f.node.IsSequence()) {
    return MustBe(f.node, f.path, "a list of walls");
  }
  for (size_t i = 0; i < f.node.size(); ++i) {
    if (absl::Status s = ParseWall(f.node[i], Index("walls", i), i); !s.ok()) return s;
  }
  return absl::OkStatus();
}

absl::Status SceneParser::ParseRandomPack(const Field& f, const ParticleInit& base,
                                          int size_group_base) {
  const std::string& p = f.path;
  const YAML::Node& n = f.node;
  absl::Status s;
  if (s = Keys(n, p, {"min", "max", "count", "mass", "seed", "sizes", "max_attempts"}); !s.ok()) {
    return s;
  }
  RandomPack pack;
  if (s = Vector(Get(n, p, "min"), kCoordinate, &pack.lo, true); !s.ok()) return s;
  const Field max = Get(n, p, "max");
  if (s = Vector(max, kCoordinate, &pack.hi, true); !s.ok()) return s;
  for (int k = 0; k < 3; ++k) {
    if (!(pack.hi[k] > pack.lo[k])) {
      return Error(max.node, absl::StrFormat("%s[%d]=%s must be > %s.min[%d]=%s", max.path, k,
                                             Num(pack.hi[k]), p, k, Num(pack.lo[k])));
    }
  }
  const Field count_field = Get(n, p, "count");
  const Field mass_field = Get(n, p, "mass");
  if (count_field.present() == mass_field.present()) {
    return Error(n,
                 absl::StrFormat("%s: give exactly one of `count` (particles) or `mass` (kg)", p));
  }
  int64_t count = 0;
  double mass = 0.0;
  if (s = Integer(count_field, 1, kMaxParticles, &count, false); !s.ok()) return s;
  if (s = Number(mass_field, OpenLow(0, 1e7, "kg"), &mass, false); !s.ok()) return s;
  if (s = Integer(Get(n, p, "seed"), 0, std::numeric_limits<int64_t>::max(), &pack.seed, false);
      !s.ok()) {
    return s;
  }
  if (s = Integer(Get(n, p, "max_attempts"), 1, 1'000'000'000, &pack.max_attempts, false);
      !s.ok()) {
    return s;
  }
  if (s = ParsePackSizes(Get(n, p, "sizes"), size_group_base, &pack.sizes); !s.ok()) return s;
  if (s = CountPack(mass_field, count, mass, base.material, &pack); !s.ok()) return s;
  if (pack.total == 0) {
    return Error(n, absl::StrFormat("%s: the count or mass gives no particle of any size", p));
  }
  if (pack.total + static_cast<int64_t>(scene_.particles.size()) > kMaxParticles) {
    return Error(n, absl::StrFormat("%s: %d particles; a scene holds at most %d", p, pack.total,
                                    kMaxParticles));
  }
  for (size_t k = 0; k < pack.sizes.size(); ++k) {
    if (pack.counts[k] == 0) continue;
    for (int d = 0; d < 3; ++d) {
      if (!(pack.hi[d] - pack.lo[d] > pack.sizes[k].diameter)) {
        return Error(max.node, absl::StrFormat("%s: the box (%s m along axis %d) is too small for "
                                               "diameter %s m",
                                               p, Num(pack.hi[d] - pack.lo[d]), d,
                                               Num(pack.sizes[k].diameter)));
      }
    }
  }
  return PlaceRandomPack(f, pack, base, size_group_base);
}

// The size classes of a random pack, sorted by descending diameter (stable for equal ones).
absl::Status SceneParser::ParsePackSizes(const Field& sizes_field, int size_group_base,
                                         std::vector<SizeClass>* out) {
  absl::Status s;
  if (!sizes_field.present()) return Missing(sizes_field, "a list of {diameter, mass_fraction}");
  if (!sizes_field.node.IsSequence() || sizes_field.node.size() == 0) {
    return MustBe(sizes_field.node, sizes_field.path, "a list of {diameter, mass_fraction}");
  }
  std::vector<SizeClass> sizes;
  double fraction_sum = 0.0;
  for (size_t k = 0; k < sizes_field.node.size(); ++k) {
    const YAML::Node item = sizes_field.node[k];
    const std::string ip = Index(sizes_field.path, k);
    if (s = Keys(item, ip, {"diameter", "mass_fraction"}); !s.ok()) return s;
    SizeClass c;
    if (s = Number(Get(item, ip, "diameter"), OpenLow(0, 20, "m"), &c.diameter, true); !s.ok())
      return s;
    if (s = Number(Get(item, ip, "mass_fraction"), OpenLow(0, 1, ""), &c.mass_fraction, true);
        !s.ok()) {
      return s;
    }
    fraction_sum += c.mass_fraction;
    sizes.push_back(c);
  }
  if (std::abs(fraction_sum - 1.0) > 1e-6) {
    return Error(sizes_field.node, absl::StrFormat("%s: the mass fractions add up to %s; they must "
                                                   "add up to 1",
                                                   sizes_field.path, Num(fraction_sum)));
  }
  if (size_group_base + static_cast<int>(sizes.size()) - 1 > 255) {
    return Error(
        sizes_field.node,
        absl::StrFormat("%s: size groups %d..%d exceed 255", sizes_field.path, size_group_base,
                        size_group_base + static_cast<int>(sizes.size()) - 1));
  }
  std::stable_sort(sizes.begin(), sizes.end(),
                   [](const SizeClass& a, const SizeClass& b) { return a.diameter > b.diameter; });
  *out = std::move(sizes);
  return absl::OkStatus();
}

// How many particles of each size class a pack of `count` particles or `mass` kg holds
// (mass fractions turned into numbers; largest remainders keep a count exact).
absl::Status SceneParser::CountPack(const Field& mass_field, int64_t count, double mass,
                                    int material, RandomPack* pack) {
  const std::vector<SizeClass>& sizes = pack->sizes;
  const double density = scene_.config.materials[material].density;
  std::vector<int64_t> counts(sizes.size(), 0);
  std::vector<double> one_mass(sizes.size());
  for (size_t k = 0; k < sizes.size(); ++k)
    one_mass[k] = SphereMass(0.5 * sizes[k].diameter, density);
  if (mass_field.present()) {
    for (size_t k = 0; k < sizes.size(); ++k) {
      const double exact = sizes[k].mass_fraction * mass / one_mass[k];
      if (exact > double(kMaxParticles)) {
        return MustBe(mass_field.node, mass_field.path,
                      absl::StrFormat("small enough for at most %d particles", kMaxParticles));
      }
      counts[k] = std::llround(exact);
    }
  } else {
    // Number fractions from mass fractions; largest remainders keep the total exact.
    double weight_sum = 0.0;
    for (size_t k = 0; k < sizes.size(); ++k) weight_sum += sizes[k].mass_fraction / one_mass[k];
    std::vector<std::pair<double, size_t>> remainders;
    int64_t assigned = 0;
    for (size_t k = 0; k < sizes.size(); ++k) {
      const double exact = double(count) * (sizes[k].mass_fraction / one_mass[k]) / weight_sum;
      counts[k] = static_cast<int64_t>(std::floor(exact));
      assigned += counts[k];
      remainders.emplace_back(exact - double(counts[k]), k);
    }
    std::stable_sort(remainders.begin(), remainders.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    for (size_t r = 0; assigned < count && r < remainders.size(); ++r, ++assigned) {
      ++counts[remainders[r].second];
    }
  }
  pack->counts = counts;
  pack->total = 0;
  for (int64_t c : counts) pack->total += c;
  return absl::OkStatus();
}

// Random sequential addition, largest first, of the pack's particles into its box.
// Overlap tests of random sequential addition: one hashed grid per size class, its cells
// one class diameter wide (and at least 2^-20 of the box), so that a particle meets at
// most 3 x 3 x 3 cells of each class placed before it (larger first), whatever the size
// ratio. One grid of the largest diameter had small particles scan whole crowds of each
// other in one cell: quadratic, a hang of over 30 s in the scene fuzzer for a 1 m class
// beside 2.5 mm ones (tests/fuzz/corpus/scene/timeout-b3814e99...).
class PackGrid {
 public:
  PackGrid(const Vec3& lo, const Vec3& hi, const std::vector<SizeClass>& sizes) : lo_(lo) {
    const double widest = (hi - lo).maxCoeff();
    for (const SizeClass& size : sizes) {
      Level level;
      level.cell = std::max(size.diameter, widest / double(int64_t{1} << 20));
      level.radius = 0.5 * size.diameter;
      for (int d = 0; d < 3; ++d) {
        level.dims[d] = static_cast<int64_t>(std::floor((hi[d] - lo[d]) / level.cell)) + 1;
      }
      levels_.push_back(std::move(level));
    }
  }

  // Whether a sphere at x of radius r overlaps any sphere added so far.
  bool Overlaps(const Vec3& x, double r) const {
    for (const Level& level : levels_) {
      if (level.cells.empty()) continue;
      const double reach = r + level.radius;
      int64_t from[3], to[3];
      for (int d = 0; d < 3; ++d) {
        from[d] = CellOf(level, x[d] - reach, d);
        to[d] = CellOf(level, x[d] + reach, d);
      }
      for (int64_t i = from[0]; i <= to[0]; ++i) {
        for (int64_t j = from[1]; j <= to[1]; ++j) {
          for (int64_t k = from[2]; k <= to[2]; ++k) {
            const auto it = level.cells.find(Key(i, j, k));
            if (it == level.cells.end()) continue;
            for (uint32_t other : it->second) {
              const double touch = r + radii_[other];
              if ((centres_[other] - x).squaredNorm() < touch * touch) return true;
            }
          }
        }
      }
    }
    return false;
  }

  void Add(size_t size_class, const Vec3& x, double r) {
    Level& level = levels_[size_class];
    level.cells[Key(CellOf(level, x[0], 0), CellOf(level, x[1], 1), CellOf(level, x[2], 2))]
        .push_back(static_cast<uint32_t>(centres_.size()));
    centres_.push_back(x);
    radii_.push_back(r);
  }
  const Vec3& last() const { return centres_.back(); }
  size_t size() const { return centres_.size(); }

 private:
  struct Level {
    double cell = 0.0, radius = 0.0;
    int64_t dims[3] = {1, 1, 1};
    std::unordered_map<uint64_t, std::vector<uint32_t>> cells;
  };
  int64_t CellOf(const Level& level, double coordinate, int d) const {
    const double c = std::floor((coordinate - lo_[d]) / level.cell);
    return std::clamp<int64_t>(static_cast<int64_t>(std::clamp(c, -1.0, 1e15)), 0,
                               level.dims[d] - 1);
  }
  static uint64_t Key(int64_t i, int64_t j, int64_t k) {
    return static_cast<uint64_t>(i) | (static_cast<uint64_t>(j) << 21) |
           (static_cast<uint64_t>(k) << 42);
  }
  Vec3 lo_;
  std::vector<Level> levels_;
  std::vector<Vec3> centres_;
  std::vector<double> radii_;
};

absl::Status SceneParser::PlaceRandomPack(const Field& f, const RandomPack& pack,
                                          const ParticleInit& base, int size_group_base) {
  const Vec3& lo = pack.lo;
  const Vec3& hi = pack.hi;
  const std::vector<SizeClass>& sizes = pack.sizes;
  // Random sequential addition, largest first, overlaps rejected.
  PackGrid grid(lo, hi, sizes);
  std::mt19937_64 rng(static_cast<uint64_t>(pack.seed));
  double placed_volume = 0.0;
  const double box_volume = (hi - lo).prod();
  for (size_t k = 0; k < sizes.size(); ++k) {
    const double r = 0.5 * sizes[k].diameter;
    const Vec3 span = (hi - lo).array() - 2.0 * r;
    for (int64_t q = 0; q < pack.counts[k]; ++q) {
      bool placed = false;
      for (int64_t attempt = 0; attempt < pack.max_attempts && !placed; ++attempt) {
        Vec3 x;
        for (int d = 0; d < 3; ++d) x[d] = lo[d] + r + Uniform(rng) * span[d];
        if (grid.Overlaps(x, r)) continue;
        grid.Add(k, x, r);
        placed_volume += 4.0 / 3.0 * kPi * r * r * r;
        placed = true;
      }
      if (!placed) {
        return Error(f.node,
                     absl::StrFormat("%s: could not place particle %d of %d (diameter %s m) "
                                     "after max_attempts=%d tries; the box is %.1f%% full — "
                                     "enlarge the box, or lower count/mass",
                                     f.path, grid.size() + 1, pack.total, Num(sizes[k].diameter),
                                     pack.max_attempts, 100.0 * placed_volume / box_volume));
      }
      ParticleInit init = base;
      init.position = grid.last();
      init.radius = r;
      init.size_group = static_cast<uint8_t>(size_group_base + static_cast<int>(k));
      scene_.particles.push_back(init);
    }
  }
  return absl::OkStatus();
}

absl::Status SceneParser::ParseGroup(const YAML::Node& n, const std::string& path) {
  if (absl::Status s = Keys(n, path,
                            {"material", "size_group", "velocity", "rotation_locked", "explicit",
                             "lattice", "random_pack"});
      !s.ok()) {
    return s;
  }
  int kinds = 0;
  for (const char* k : {"explicit", "lattice", "random_pack"}) kinds += Get(n, path, k).present();
  if (kinds != 1) {
    return Error(n, absl::StrFormat("%s: give exactly one of explicit, lattice, random_pack "
                                    "(got %d)",
                                    path, kinds));
  }
  absl::Status s;
  int material = 0;
  if (s = MaterialName(Get(n, path, "material"), &material); !s.ok()) return s;
  int64_t size_group = 0;
  if (s = Integer(Get(n, path, "size_group"), 0, 255, &size_group, false); !s.ok()) return s;
  Vec3 velocity = Vec3::Zero();
  if (s = Vector(Get(n, path, "velocity"), kVelocity, &velocity, false); !s.ok()) return s;
  bool rotation_locked = false;
  if (s = Boolean(Get(n, path, "rotation_locked"), &rotation_locked); !s.ok()) return s;
  ParticleInit base;
  base.velocity = velocity;
  base.rotation_locked = rotation_locked;
  base.material = static_cast<uint16_t>(material);
  base.size_group = static_cast<uint8_t>(size_group);

  if (const Field f = Get(n, path, "explicit"); f.present()) {
    if (!f.node.IsSequence() || f.node.size() == 0) {
      return MustBe(f.node, f.path, "a list of [x, y, z, radius]");
    }
    if (static_cast<int64_t>(scene_.particles.size() + f.node.size()) > kMaxParticles) {
      return Error(
          f.node, absl::StrFormat("%s: a scene holds at most %d particles", f.path, kMaxParticles));
    }
    for (size_t k = 0; k < f.node.size(); ++k) {
      const YAML::Node row = f.node[k];
      const std::string rp = Index(f.path, k);
      if (!row.IsSequence() || row.size() != 4) {
        return MustBe(row, rp, "[x, y, z, radius] (4 numbers, m)");
      }
      ParticleInit p = base;
      for (int d = 0; d < 3; ++d) {
        if (s = NumberNode(row[d], Index(rp, d), kCoordinate, &p.position[d]); !s.ok()) return s;
      }
      if (s = NumberNode(row[3], Index(rp, 3), {0, 10, true, true, "m"}, &p.radius); !s.ok())
        return s;
      scene_.particles.push_back(p);
    }
    return absl::OkStatus();
  }
  if (const Field f = Get(n, path, "lattice"); f.present()) {
    if (s = Keys(f.node, f.path, {"min", "max", "spacing", "radius"}); !s.ok()) return s;
    Vec3 lo, hi;
    double spacing = 0.0, radius = 0.0;
    if (s = Vector(Get(f.node, f.path, "min"), kCoordinate, &lo, true); !s.ok()) return s;
    const Field max = Get(f.node, f.path, "max");
    if (s = Vector(max, kCoordinate, &hi, true); !s.ok()) return s;
    for (int d = 0; d < 3; ++d) {
      if (!(hi[d] >= lo[d])) {
        return Error(max.node, absl::StrFormat("%s[%d]=%s must be >= %s.min[%d]=%s", max.path, d,
                                               Num(hi[d]), f.path, d, Num(lo[d])));
      }
    }
    if (s = Number(Get(f.node, f.path, "spacing"), OpenLow(0, 20, "m"), &spacing, true); !s.ok())
      return s;
    if (s = Number(Get(f.node, f.path, "radius"), OpenLow(0, 0.5 * spacing, "m (half the spacing)"),
                   &radius, true);
        !s.ok()) {
      return s;
    }
    int64_t per_axis[3];
    double total = 1.0;
    for (int d = 0; d < 3; ++d) {
      per_axis[d] = static_cast<int64_t>(std::floor((hi[d] - lo[d]) / spacing + 1e-9)) + 1;
      total *= double(per_axis[d]);
    }
    if (total + double(scene_.particles.size()) > double(kMaxParticles)) {
      return Error(f.node, absl::StrFormat("%s: %.0f particles; a scene holds at most %d", f.path,
                                           total, kMaxParticles));
    }
    for (int64_t k = 0; k < per_axis[2]; ++k) {
      for (int64_t j = 0; j < per_axis[1]; ++j) {
        for (int64_t i = 0; i < per_axis[0]; ++i) {
          ParticleInit p = base;
          p.position = lo + spacing * Vec3(double(i), double(j), double(k));
          p.radius = radius;
          scene_.particles.push_back(p);
        }
      }
    }
    return absl::OkStatus();
  }
  return ParseRandomPack(Get(n, path, "random_pack"), base, static_cast<int>(size_group));
}

absl::Status SceneParser::ParseParticles(const Field& f) {
  if (!f.present()) return Missing(f, "a list of particle groups");
  if (!f.node.IsSequence() || f.node.size() == 0) {
    return MustBe(f.node, f.path, "a list of particle groups");
  }
  for (size_t i = 0; i < f.node.size(); ++i) {
    if (absl::Status s = ParseGroup(f.node[i], Index("particles", i)); !s.ok()) return s;
  }
  return absl::OkStatus();
}

absl::Status SceneParser::ParseOutput(const Field& f) {
  OutputSpec& out = scene_.output;
  out.directory = "out/" + scene_.name;
  if (!f.present() || f.node.IsNull()) return absl::OkStatus();
  if (absl::Status s =
          Keys(f.node, f.path,
               {"directory", "state_times", "vtk_format", "energy_interval", "contact_interval"});
      !s.ok()) {
    return s;
  }
  if (absl::Status s = String(Get(f.node, f.path, "directory"), &out.directory, false); !s.ok())
    return s;
  if (out.directory.empty()) {
    return MustBe(f.node["directory"], "output.directory", "non-empty text");
  }
  if (const Field vf = Get(f.node, f.path, "vtk_format"); vf.present()) {
    std::string name;
    if (absl::Status s = Choice(vf, {"ascii", "binary"}, &name); !s.ok()) return s;
    out.vtk_format = *ParseVtkFormat(name);
  }
  const Range times = Closed(0, scene_.duration, "s (the duration)");
  const Field st = Get(f.node, f.path, "state_times");
  if (st.present()) {
    if (!st.node.IsSequence()) {
      return MustBe(st.node, st.path, "a list of times, each " + times.Rule());
    }
    for (size_t k = 0; k < st.node.size(); ++k) {
      double t = 0.0;
      if (absl::Status s = NumberNode(st.node[k], Index(st.path, k), times, &t); !s.ok()) return s;
      if (!out.state_times.empty() && !(t > out.state_times.back())) {
        return Error(
            st.node[k],
            absl::StrFormat("%s=%s must be later than the time before it (%s s)", Index(st.path, k),
                            st.node[k].Scalar(), Num(out.state_times.back())));
      }
      out.state_times.push_back(t);
    }
  }
  for (auto [key, target] : {std::pair{"energy_interval", &out.energy_interval},
                             std::pair{"contact_interval", &out.contact_interval}}) {
    const Field field = Get(f.node, f.path, key);
    if (absl::Status s =
            Number(field, Closed(0, scene_.duration, "s (the duration)"), target, false);
        !s.ok()) {
      return s;
    }
    if (*target > 0.0 && scene_.duration / *target > double(kMaxSeriesRows)) {
      return MustBe(field.node, field.path,
                    absl::StrFormat("at least %s s: a smaller one gives more than %d rows",
                                    Num(scene_.duration / double(kMaxSeriesRows)), kMaxSeriesRows));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<Scene> SceneParser::Parse(const std::string& text) {
  absl::StatusOr<YAML::Node> loaded = reader_.Load(text);
  if (!loaded.ok()) return loaded.status();
  const YAML::Node root = *loaded;
  const std::vector<std::string> top = {
      "name", "description", "domain",   "materials", "model",     "interactions", "time_step",
      "skin", "threads",     "duration", "walls",     "particles", "output"};
  if (!root.IsDefined() || root.IsNull()) {
    // An empty document has no node to take a line from: the scene is empty from line 1.
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s:1: (top): required (materials, model, duration, particles): the scene is empty",
        source_));
  }
  if (absl::Status s = Keys(root, "", top); !s.ok()) return s;
  const YAML::Node& r = root;
  absl::Status s;

  scene_.name = fs::path(source_).stem().string();
  if (scene_.name.empty()) scene_.name = "scene";
  if (s = String(Get(r, "", "name"), &scene_.name, false); !s.ok()) return s;
  if (scene_.name.empty() || scene_.name.find_first_of("/\\") != std::string::npos) {
    return MustBe(r["name"], "name", "non-empty text without '/'");
  }
  std::string description;
  if (s = String(Get(r, "", "description"), &description, false); !s.ok()) return s;
  if (s = ParseMaterials(Get(r, "", "materials")); !s.ok()) return s;
  if (s = ParseModel(Get(r, "", "model")); !s.ok()) return s;
  if (s = ParseInteractions(Get(r, "", "interactions")); !s.ok()) return s;
  if (s = ParseTimeStep(Get(r, "", "time_step")); !s.ok()) return s;
  if (s = Number(Get(r, "", "skin"), Closed(0, 1, "m"), &scene_.config.skin, false); !s.ok())
    return s;
  int64_t threads = 0;
  if (s = Integer(Get(r, "", "threads"), 0, 1024, &threads, false); !s.ok()) return s;
  scene_.config.threads = static_cast<int>(threads);
  if (s = Number(Get(r, "", "duration"), OpenLow(0, 1e6, "s"), &scene_.duration, true); !s.ok())
    return s;
  if (s = ParseDomain(Get(r, "", "domain")); !s.ok()) return s;
  if (s = ParseWalls(Get(r, "", "walls")); !s.ok()) return s;
  if (s = ParseParticles(Get(r, "", "particles")); !s.ok()) return s;
  if (s = ParseOutput(Get(r, "", "output")); !s.ok()) return s;
  return std::move(scene_);
}

// Output steps: what to do when the run reaches a step.
struct Event {
  int state = -1;  // index into output.state_times
  bool energy = false;
  bool contacts = false;
};

std::string Csv(double v) { return fmt::format("{}", v); }

// The steps at which a scene writes its outputs: a state at each state time, an energy and
// a contact row at every interval, and the end of the run.
absl::StatusOr<std::map<int64_t, Event>> ScheduleOutputs(const Scene& scene, double dt,
                                                         int64_t total) {
  auto step_of = [&](double t) { return std::clamp<int64_t>(std::llround(t / dt), 0, total); };
  const OutputSpec& out = scene.output;
  std::map<int64_t, Event> events;
  for (size_t k = 0; k < out.state_times.size(); ++k) {
    Event& e = events[step_of(out.state_times[k])];
    if (e.state >= 0) {
      spdlog::warn("scene {}: state_times {} s and {} s fall on the same step; writing it once",
                   scene.name, out.state_times[e.state], out.state_times[k]);
      continue;
    }
    e.state = static_cast<int>(k);
  }
  for (auto [interval, is_energy] :
       {std::pair{out.energy_interval, true}, std::pair{out.contact_interval, false}}) {
    if (!(interval > 0.0)) continue;
    if (scene.duration / interval > double(kMaxSeriesRows)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "scene %s: output.%s=%g s gives more than %d rows", scene.name,
          is_energy ? "energy_interval" : "contact_interval", interval, kMaxSeriesRows));
    }
    for (int64_t k = 0;; ++k) {
      const double t = double(k) * interval;
      if (t > scene.duration * (1.0 + 1e-12)) break;
      Event& e = events[step_of(t)];
      (is_energy ? e.energy : e.contacts) = true;
    }
  }
  events[total];  // the end of the run
  return events;
}

// What a running scene writes: its states (CSV, VTU and ParaView collections) as they
// come, and its series (energies, contacts, removed particles) at the end or on a failure.
class SceneWriter {
 public:
  SceneWriter(const Scene& scene, const Simulation& sim, fs::path dir, SceneSummary& summary)
      : scene_(scene), sim_(sim), dir_(std::move(dir)), summary_(summary) {
    for (const Wall& w : sim.walls()) has_mesh_ = has_mesh_ || w.kind == Wall::Kind::kMesh;
  }
  absl::Status Handle(const Event& e);
  absl::Status WriteSeries();

 private:
  absl::Status Write(const std::string& name, const std::string& contents);
  absl::Status WriteState(int state);

  const Scene& scene_;
  const Simulation& sim_;
  const fs::path dir_;
  SceneSummary& summary_;
  bool has_mesh_ = false;
  std::string energy_rows_, contact_rows_;
  std::vector<std::pair<double, std::string>> particle_frames_, wall_frames_;
};

absl::Status SceneWriter::Write(const std::string& name, const std::string& contents) {
  const std::string path = (dir_ / name).string();
  if (absl::Status s = WriteFileAtomically(path, contents); !s.ok()) return s;
  summary_.files_written.push_back(path);
  return absl::OkStatus();
}

absl::Status SceneWriter::WriteSeries() {
  const OutputSpec& out = scene_.output;
  if (out.energy_interval > 0.0) {
    if (absl::Status s = Write(
            "energies.csv",
            "time_s,translational_J,rotational_J,potential_J,elastic_J,total_J\n" + energy_rows_);
        !s.ok()) {
      return s;
    }
  }
  if (out.contact_interval > 0.0) {
    if (absl::Status s =
            Write("contacts.csv", "time_s,particle_particle,particle_wall\n" + contact_rows_);
        !s.ok()) {
      return s;
    }
  }
  for (auto [name, frames] :
       {std::pair{"particles.pvd", &particle_frames_}, std::pair{"walls.pvd", &wall_frames_}}) {
    if (frames->empty()) continue;
    if (absl::Status s = Write(name, PvdCollection(*frames)); !s.ok()) return s;
  }
  if (!sim_.removed().empty()) {
    std::string rows = "id,size_group,time_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,mass_kg\n";
    for (const RemovedParticle& r : sim_.removed()) {
      rows += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", r.id, int{r.size_group}, r.time,
                          r.position.x(), r.position.y(), r.position.z(), r.velocity.x(),
                          r.velocity.y(), r.velocity.z(), r.mass);
    }
    if (absl::Status s = Write("removed.csv", rows); !s.ok()) return s;
  }
  return absl::OkStatus();
}

absl::Status SceneWriter::WriteState(int state) {
  const double t = sim_.time();
  const OutputSpec& out = scene_.output;
  const std::string stem = fmt::format("{:04d}", state);
  const std::string csv = (dir_ / ("particles_" + stem + ".csv")).string();
  const std::string vtu_name = "particles_" + stem + ".vtu";
  const std::string vtu = (dir_ / vtu_name).string();
  if (absl::Status s = WriteParticlesCsv(sim_, csv); !s.ok()) return s;
  summary_.files_written.push_back(csv);
  if (absl::Status s = WriteParticlesVtu(sim_, vtu, out.vtk_format); !s.ok()) return s;
  summary_.files_written.push_back(vtu);
  particle_frames_.emplace_back(t, vtu_name);
  if (has_mesh_) {
    const std::string walls_name = "walls_" + stem + ".vtu";
    const std::string walls = (dir_ / walls_name).string();
    if (absl::Status s = WriteWallsVtu(sim_, walls, out.vtk_format); !s.ok()) return s;
    summary_.files_written.push_back(walls);
    wall_frames_.emplace_back(t, walls_name);
  }
  spdlog::info("scene {}: t={:.6g} s, state {} written ({} particles)", scene_.name, t, stem,
               sim_.particles().size());
  return absl::OkStatus();
}

absl::Status SceneWriter::Handle(const Event& e) {
  const double t = sim_.time();
  if (e.state >= 0) {
    if (absl::Status s = WriteState(e.state); !s.ok()) return s;
  }
  if (e.energy) {
    const EnergyReport r = sim_.Energies();
    energy_rows_ += fmt::format("{},{},{},{},{},{}\n", Csv(t), r.translational, r.rotational,
                                r.potential, r.elastic, r.Total());
  }
  if (e.contacts) {
    const ContactCounts c = sim_.contacts();
    contact_rows_ += fmt::format("{},{},{}\n", Csv(t), c.particle_particle, c.particle_wall);
  }
  return absl::OkStatus();
}

// Runs the simulation to step `target` in chunks of at most `chunk` steps, reporting
// progress. The elastic energy is that of the last force evaluation: with `needs_elastic`
// it is tracked in the step that ends on the target.
absl::Status AdvanceTo(Simulation& sim, int64_t target, bool needs_elastic, int64_t chunk,
                       int64_t total, const std::function<void(double fraction)>& progress) {
  while (sim.step_count() < target) {
    const int64_t n = std::min(chunk, target - sim.step_count());
    const bool last = sim.step_count() + n == target;
    absl::Status s;
    if (last && needs_elastic) {
      if (n > 1) s = sim.Run(n - 1);
      if (s.ok()) {
        sim.TrackElasticEnergy(true);
        s = sim.Run(1);
        sim.TrackElasticEnergy(false);
      }
    } else {
      s = sim.Run(n);
    }
    if (!s.ok()) return s;
    if (progress) progress(double(sim.step_count()) / double(total));
  }
  return absl::OkStatus();
}

void LogTimeStep(const Scene& scene, const Simulation& sim) {
  const TimeStepReport& ts = sim.time_step();
  spdlog::info(
      "scene {}: {} particles, {} walls, {} thread(s); time_step {:.4g} s{} (stable_time_step "
      "{:.4g} s, resolved_time {:.4g} s, contact_duration {:.4g} s, critical radius {:.4g} mm "
      "against {})",
      scene.name, sim.particles().size(), sim.walls().size(), sim.threads(), ts.time_step,
      ts.forced ? " FORCED above the stable step" : "", ts.stable_time_step, ts.resolved_time,
      ts.contact_duration, 1e3 * ts.critical_radius, ts.critical_is_wall ? "a wall" : "a particle");
  if (ts.forced) {
    spdlog::warn(
        "scene {}: time_step {:.4g} s is above the stable {:.4g} s (forced); the contact "
        "law is under-resolved",
        scene.name, ts.time_step, ts.stable_time_step);
  }
}

}  // namespace

absl::StatusOr<Scene> ParseScene(const std::string& yaml_text, const std::string& source_name,
                                 const std::string& base_dir) {
  try {
    SceneParser parser(source_name, base_dir);
    return parser.Parse(yaml_text);
  } catch (const YAML::Exception& e) {
    // A YAML error that escaped the field readers: still file:line first.
    return absl::InvalidArgumentError(
        e.mark.is_null() ? absl::StrFormat("%s: %s", source_name, e.msg)
                         : absl::StrFormat("%s:%d: %s", source_name, e.mark.line + 1, e.msg));
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrFormat("%s: %s", source_name, e.what()));
  }
}

absl::StatusOr<Scene> LoadSceneFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrFormat("%s: cannot open the scene file", path));
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad())
    return absl::UnavailableError(absl::StrFormat("%s: cannot read the scene file", path));
  std::string base_dir = fs::path(path).parent_path().string();
  if (base_dir.empty()) base_dir = ".";
  return ParseScene(text.str(), path, base_dir);
}

absl::StatusOr<SceneSummary> RunScene(Scene& scene,
                                      const std::function<void(double fraction)>& progress) {
  const auto started = std::chrono::steady_clock::now();
  if (!(scene.duration > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("scene %s: duration=%g must be > 0 s", scene.name, scene.duration));
  }
  SimulationConfig config = scene.config;
  // The particle VTU files show each particle's contact forces.
  config.track_contact_forces = !scene.output.state_times.empty();
  absl::StatusOr<std::unique_ptr<Simulation>> created =
      Simulation::Create(std::move(config), scene.particles);
  if (!created.ok()) {
    return absl::Status(created.status().code(),
                        absl::StrFormat("scene %s: %s", scene.name, created.status().message()));
  }
  Simulation& sim = **created;
  LogTimeStep(scene, sim);
  const double dt = sim.time_step().time_step;
  const double steps_exact = scene.duration / dt;
  if (steps_exact > 9e15) {
    return absl::InvalidArgumentError(
        absl::StrFormat("scene %s: duration %g s needs %g steps of %g s", scene.name,
                        scene.duration, steps_exact, dt));
  }
  const int64_t total = std::max<int64_t>(1, std::llround(steps_exact));
  absl::StatusOr<std::map<int64_t, Event>> events = ScheduleOutputs(scene, dt, total);
  if (!events.ok()) return events.status();

  const OutputSpec& out = scene.output;
  const std::string directory = out.directory.empty() ? "out/" + scene.name : out.directory;
  {
    std::error_code ec;
    fs::create_directories(directory, ec);
    if (ec) {
      return absl::UnavailableError(
          absl::StrFormat("scene %s: cannot create output directory "
                          "'%s': %s",
                          scene.name, directory, ec.message()));
    }
  }
  SceneSummary summary;
  summary.time_step = dt;
  SceneWriter writer(scene, sim, fs::path(directory), summary);
  // On a failure the series so far are still written.
  auto fail = [&](absl::Status status) -> absl::Status {
    if (absl::Status s = writer.WriteSeries(); !s.ok()) {
      spdlog::error("scene {}: {}", scene.name, std::string(s.message()));
    }
    return status;
  };

  if (progress) progress(0.0);
  const int64_t chunk = std::max<int64_t>(1, total / 200);
  for (const auto& [target, event] : *events) {
    const bool needs_elastic = event.energy || target == total;  // and the summary's
    if (absl::Status s = AdvanceTo(sim, target, needs_elastic, chunk, total, progress); !s.ok()) {
      return fail(absl::Status(s.code(), absl::StrFormat("scene %s: %s", scene.name, s.message())));
    }
    if (absl::Status s = writer.Handle(event); !s.ok()) return fail(s);
  }
  if (absl::Status s = writer.WriteSeries(); !s.ok()) return s;

  summary.steps = sim.step_count();
  summary.simulated_time = sim.time();
  summary.particles = static_cast<int64_t>(sim.particles().size());
  summary.neighbour_builds = sim.neighbour_builds();
  summary.final_energy = sim.Energies();
  summary.final_contacts = sim.contacts();
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (progress) progress(1.0);
  spdlog::info(
      "scene {}: {} steps, {:.6g} s simulated in {:.2f} s wall time; {} particles ({} removed), "
      "{} neighbour-list builds, {} files in {}",
      scene.name, summary.steps, summary.simulated_time, summary.wall_seconds, summary.particles,
      sim.removed().size(), summary.neighbour_builds, summary.files_written.size(), directory);
  return summary;
}

}  // namespace dem
