#pragma once
// The DEM engine: velocity-Verlet time stepping of spheres against each other and
// rigid walls, with a Verlet neighbour list (linked cells, skin) whose per-contact
// history survives rebuilds. Every floating-point sum has a fixed order, so the
// same input gives bit-identical states for any number of threads.
//
// This header is the engine's interface: its state, neighbour lists, chunk passes and
// TBB arena live in Simulation::Impl (dem/simulation_impl.h, private to
// dem/simulation*.cpp). Each public method forwards to it once per call.
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "dem/contact_model.h"
#include "dem/material.h"
#include "dem/model_spec.h"
#include "dem/particles.h"
#include "dem/walls.h"

namespace dem {

// The automatic step is dt = t_resolved / N, t_resolved the shortest stage of the stiffest,
// lightest impact (for hysteretic_linear the unloading quarter period). Velocity Verlet on
// that spring is stable while omega dt = pi / (2 N) < 2, N > 0.8; the floor of 4 keeps
// omega dt <= 0.39, where the discrete unloading still ends within a step of the exact one.
// How N moves restitution, the lab-test angles and the cutter's extraction, measured
// against their replicate noise: docs/physics.md "Time step".
inline constexpr int kMinStepsPerResolvedTime = 4;
inline constexpr int kDefaultStepsPerResolvedTime = 10;

struct SimulationConfig {
  std::vector<Material> materials;
  ModelSpec model;
  std::vector<ParamOverride> overrides;
  std::vector<Wall> walls;
  double time_step = 0.0;           // s; 0 = computed from the contact law
  int steps_per_resolved_time = kDefaultStepsPerResolvedTime;  // N in dt = t_resolved / N
  bool force_time_step = false;     // accept a time_step above the stable one
  double skin = 0.0;                // m; 0 = half the smallest diameter
  int threads = 0;                  // 0 = all cores
  // Particles leaving this box are removed (and reported) at the next list rebuild.
  std::optional<std::pair<Vec3, Vec3>> domain;
  // Most particles alive at once (0 = no cap): a service's guard against a job that
  // would exhaust its worker's memory. Exceeding it fails Create or AddParticles.
  int64_t max_particles = 0;
  // Keeps, per particle, the sum of the magnitudes of its contact forces at each force
  // evaluation (contact_force_sums()), for output: one square root per contact, and no
  // effect on the motion.
  bool track_contact_forces = false;
};

struct TimeStepReport {
  double time_step = 0.0;          // s, used
  double stable_time_step = 0.0;   // s, t_resolved / kMinStepsPerResolvedTime
  double resolved_time = 0.0;      // s, shortest stage of the critical impact
  double contact_duration = 0.0;   // s, full duration of the critical impact
  double critical_radius = 0.0;    // m, smaller particle of the critical pair
  bool critical_is_wall = false;
  bool forced = false;
};

struct EnergyReport {
  double translational = 0.0;  // J
  double rotational = 0.0;     // J
  double potential = 0.0;      // J, body fields (gravity)
  double elastic = 0.0;        // J, recoverable normal spring energy at the last force evaluation
  double Total() const { return translational + rotational + potential + elastic; }
};

struct ContactCounts {
  int64_t particle_particle = 0;  // touching pairs (overlap > 0)
  int64_t particle_wall = 0;
};

struct RemovedParticle {
  uint32_t id;
  Vec3 position, velocity;
  double mass;
  uint8_t size_group;
  double time;
  Vec3 angular_velocity;  // its last state, for a scenario that keeps drawing it
  double radius;
  uint16_t material;
};

class Simulation {
 public:
  static absl::StatusOr<std::unique_ptr<Simulation>> Create(SimulationConfig config,
                                                            std::vector<ParticleInit> particles);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Advances `steps` steps; fails (with step and particle) on a non-finite state.
  absl::Status Run(int64_t steps);
  // Inserts particles now; they enter the neighbour list at the next step.
  absl::Status AddParticles(const std::vector<ParticleInit>& particles);
  // Takes these particles (persistent ids) out at the next neighbour-list rebuild, as
  // domain removals are (they move on until then; at most 64 steps), and records them in
  // removed().
  // Unknown or already removed ids are ignored.
  void RemoveParticles(const std::vector<uint32_t>& ids);
  // Forgets the removal records (a long feed would otherwise keep them all).
  void ClearRemoved();
  // Replaces the motion of a wall that has not started to move yet (a cutter triggered
  // once the stream is measured); refused for a wall already in motion.
  absl::Status SetWallMotion(size_t wall, const Motion& motion);
  // Ends a shuttle after its first `passes` legs (a sampler told to stop once it has enough
  // increments). Allowed until the next leg would start, so the path so far is unchanged;
  // refused for a wall that is not a shuttle, or once leg `passes` + 1 has begun.
  absl::Status EndShuttleAfterPass(size_t wall, int passes);

  double time() const;
  int64_t step_count() const;
  const TimeStepReport& time_step() const;
  int64_t neighbour_builds() const;
  // Wall-clock seconds spent rebuilding neighbour lists (diagnostics for the benchmark).
  double neighbour_build_seconds() const;
  const ParticleStore& particles() const;
  ParticleStore& mutable_particles();
  const std::vector<Wall>& walls() const;
  const std::vector<Material>& materials() const;
  const std::vector<RemovedParticle>& removed() const;
  // With config.track_contact_forces, each particle's sum over its contacts (particles and
  // walls) of |F|, the magnitude of the normal, adhesive and tangential force together, N,
  // from the last force evaluation, by storage index; particles added since have no entry.
  // Empty without tracking.
  const std::vector<double>& contact_force_sums() const;
  bool tracks_contact_forces() const;
  const ContactModel& model() const;
  double skin() const;
  int threads() const;

  // Energies of the current state; the elastic part needs TrackElasticEnergy(true)
  // before the last step.
  EnergyReport Energies() const;
  void TrackElasticEnergy(bool on);
  ContactCounts contacts() const;
  size_t neighbour_pairs() const;

 private:
  struct Impl;  // dem/simulation_impl.h
  explicit Simulation(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dem
