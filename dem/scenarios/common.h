#pragma once
// What every scenario shares: the ore (its size groups and grades), the paper's contact
// model and wall materials, scale presets, typed-parameter checks, and the feeder that
// turns a mass rate into particles with the size distribution by mass.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/material.h"
#include "dem/model_spec.h"
#include "dem/simulation.h"
#include "dem/particles.h"

namespace dem::scenario {

struct SizeGroup {
  double diameter_mm = 0.0;
  double mass_fraction = 0.0;  // of the lot, 0 to 1
  double grade_g_t = 0.0;      // gold grade of the group, in the ore's grade unit (g/t by default)
};
// Paper Table 4: 15.0, 13.3, 10.0, 6.3, 2.5 mm at 5/15/30/25/25 % by mass.
std::vector<SizeGroup> PaperSizeGroups();

// How much of the real problem a run simulates (docs/lab-tests.md, docs/cutter.md). `tiny`
// is the lab tests' characterisation preset: a few hundred particles, seconds a run, for
// blind trials and signatures; the cutter refuses it.
enum class Scale { kSmoke, kStandard, kPaper, kTiny };
const char* ScaleName(Scale scale);
absl::StatusOr<Scale> ParseScale(const std::string& name);
// Every scale's name, in the order a user reads them: tiny, smoke, standard, paper.
const std::vector<std::string>& ScaleNames();

// The steps per stage of the particle-stream scenarios (the cutter and the lab tests): 5,
// the largest N whose cutter extraction and bias and lab-test angles stayed within
// replicate noise of the finest step measured (docs/physics.md "Time step: what N does,
// measured"). The sphere tests, single contacts checked against their laws with no noise
// to hide an error in, and scene files keep the kernel's 10.
inline constexpr int kStreamStepsPerStage = 5;

// The ore and the contact model. Defaults are the paper's (section 2 and Solution 2 of
// Table 6); `model_spec` may be any spec the catalogue accepts.
struct OreModel {
  std::string ore_name = "paper (Magalhaes et al. 2021, Table 4)";
  std::string grade_unit = "g/t";
  std::vector<SizeGroup> groups = PaperSizeGroups();
  double density = 2830.0;         // kg/m^3 (paper Table 3: 2.83 g/cm^3)
  double particle_youngs = 1.0e7;  // Pa
  double wall_youngs = 1.0e11;     // Pa
  double poisson_ratio = 0.3;
  double belt_friction = 0.7;  // particle-belt sliding friction
  double wall_friction = 0.5;  // particle-steel (every other boundary)
  // The numerics: N in dt = t_resolved / N, a whole number (docs/physics.md "Time step").
  double steps_per_stage = kDefaultStepsPerResolvedTime;
  std::string model_spec = DefaultModelSpec();
  // Shortcuts for the three calibrated parameters; unset = as in model_spec. Optional, so
  // that no value a user can type means "unset".
  std::optional<double> rolling_friction;  // rolling.mu_r
  std::optional<double> sliding_friction;  // tangential.mu_s
  std::optional<double> attractive_force;  // adhesion f (weights of the lighter particle)
  // Declared material properties of ore, belt and steel (Ore::material_properties).
  std::map<std::string, std::map<std::string, double>> material_properties;

  static std::string DefaultModelSpec();
};

// Named contact models: `paper` (= paper-solution-2, the default), paper-solution-1 and
// paper-solution-3 (the paper's Table 6 with its section 2 contact laws).
struct NamedModel {
  std::string name, spec, summary;
};
const std::vector<NamedModel>& NamedModels();
// A named model's spec, or `text` itself when it names none (a spec to parse).
std::string ResolveModelName(const std::string& text);
// Parses a named model or a spec; a word that is neither gets the named models and a
// did-you-mean.
absl::StatusOr<ModelSpec> ParseModelOrName(const std::string& text);

// Material indices used by every scenario.
enum MaterialIndex : int { kOre = 0, kBelt = 1, kSteel = 2 };

struct BoundModel {
  std::vector<Material> materials;
  ModelSpec model;
  std::vector<ParamOverride> overrides;
  int steps_per_resolved_time = kDefaultStepsPerResolvedTime;
};
// Checks the ore (groups, density, moduli, frictions) and parses the model spec with the
// shortcuts applied; every error names the field, its value and the allowed range.
absl::StatusOr<BoundModel> BindOreModel(const OreModel& ore);
// What every scenario's simulation starts from: the bound model's materials, model,
// overrides and steps per stage, with the run's threads and particle cap (the walls and
// the domain are the scenario's own).
SimulationConfig ConfigFromModel(const BoundModel& bound, int threads, int64_t max_particles);

// "name=value must be in [lo, hi] unit" when value is outside; used by every scenario.
absl::Status CheckRange(const std::string& name, double value, double lo, double hi,
                        const std::string& unit);

// Turns mass into particles with the lot's size distribution by mass: every group is
// owed its share of each batch and gets a particle whenever it is owed more than half
// of one, so the fed distribution never departs from the target by more than one
// particle per group. Deterministic.
class StratifiedFeed {
 public:
  StratifiedFeed(const std::vector<SizeGroup>& groups, double density);
  // Starts each group owing a random fraction of a particle, in [-1/2, 1/2) of one, so
  // the times a rare coarse particle is released are a random phase of its period: without
  // it every seed releases the coarsest group at the same moments, and a stroke meets it at
  // the same point of its schedule in every replicate (docs/cutter.md, "The feed's phase").
  // The fed distribution still keeps within one particle of the target per group.
  void RandomisePhase(std::mt19937_64& rng);
  // Size groups (indices) of the particles that carry `mass` kg more of feed.
  std::vector<uint8_t> Next(double mass);
  double ParticleMass(int group) const { return particle_mass_[group]; }

 private:
  std::vector<double> fraction_, particle_mass_, owed_;
};

// Random sequential placement of spheres of the given radii (largest first) in an
// axis-aligned box, without overlap with each other or with `obstacles`; a sphere that
// finds no place after `attempts` tries is left out. Returns positions for the placed
// ones and their indices into `radii`. `inside` (optional) narrows the box to a region: a
// candidate centre p for radius r is tried only where inside(p, r) holds.
struct Placement {
  std::vector<Vec3> positions;
  std::vector<size_t> placed;
};
Placement PlaceSpheres(const std::vector<double>& radii, const Vec3& box_min, const Vec3& box_max,
                       const std::vector<std::pair<Vec3, double>>& obstacles, std::mt19937_64& rng,
                       int attempts = 200,
                       const std::function<bool(const Vec3&, double)>& inside = {});

}  // namespace dem::scenario
