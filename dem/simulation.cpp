#include "dem/simulation.h"

#include "dem/simulation_impl.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include "absl/strings/str_format.h"

namespace dem {
namespace {

// Particles are processed in fixed chunks: the chunk, not the thread, decides every
// order of summation, so results do not depend on how many threads run the chunks.
constexpr size_t kChunk = 1024;
constexpr uint32_t kNoTriangle = UINT32_MAX;
constexpr uint32_t kNoSlot = UINT32_MAX;

// One contiguous run of chunks per core (static partition: the same particles stay
// with the same core and its cache from step to step).
template <typename Body>
void ForEachChunk(size_t n, Body body) {
  const size_t chunks = (n + kChunk - 1) / kChunk;
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, chunks),
      [&](const tbb::blocked_range<size_t>& r) {
        for (size_t c = r.begin(); c != r.end(); ++c) {
          body(c, c * kChunk, std::min(n, (c + 1) * kChunk));
        }
      },
      tbb::static_partitioner());
}

inline uint64_t Key(uint32_t a, uint32_t b) { return (uint64_t{a} << 32) | b; }


// A contact found with a mesh, before the mesh's features are reconciled.
struct MeshHit {
  Vec3 point;
  Vec3 normal;
  double distance;
  Feature feature;
  uint32_t candidate;
};

// One particle's contacts with one mesh, reconciled: faces before edges before vertices,
// nearest first; a feature that does not stand out of the tangent plane of an accepted
// contact is the same contact seen through a neighbouring triangle, and is dropped. Writes
// the indices of the accepted hits to `accepted` and returns their count; marks them active.
//
// A dropped triangle's history (tangential spring, normal law's memory) goes to the
// triangle that took its contact, if that one has none yet: on a shared edge or vertex
// round-off hands the contact from triangle to triangle, and a sphere rolling over an edge
// moves to the next triangle; either way it is one contact and keeps its spring.
int ReconcileMeshHits(MeshHit* hits, int count, double tolerance, int h, double* history,
                      uint8_t* active, int* accepted) {
  if (count <= 1) {  // a plane, or one triangle in reach: nothing to reconcile
    if (count == 1) {
      accepted[0] = 0;
      active[hits[0].candidate] = 1;
    }
    return count;
  }
  std::sort(hits, hits + count, [](const MeshHit& a, const MeshHit& b) {
    if (a.feature != b.feature) return a.feature < b.feature;
    if (a.distance != b.distance) return a.distance < b.distance;
    return a.candidate < b.candidate;
  });
  int shadowed_by[16];
  int accepted_count = 0;
  for (int k = 0; k < count; ++k) {
    shadowed_by[k] = -1;
    for (int a = 0; a < accepted_count; ++a) {
      const MeshHit& kept = hits[accepted[a]];
      if ((hits[k].point - kept.point).dot(kept.normal) <= tolerance) {
        shadowed_by[k] = accepted[a];
        break;
      }
    }
    if (shadowed_by[k] < 0) accepted[accepted_count++] = k;
  }
  for (int k = 0; k < count; ++k) {
    const uint32_t dropped = hits[k].candidate;
    if (shadowed_by[k] < 0 || !active[dropped]) continue;
    const uint32_t taker = hits[shadowed_by[k]].candidate;
    if (!active[taker]) {
      std::copy_n(history + size_t{dropped} * h, h, history + size_t{taker} * h);
      active[taker] = 1;
    }
    std::fill_n(history + size_t{dropped} * h, h, 0.0);
    active[dropped] = 0;
  }
  for (int a = 0; a < accepted_count; ++a) active[hits[accepted[a]].candidate] = 1;
  return accepted_count;
}

}  // namespace

// Histories of the contacts alive before a rebuild, keyed by persistent ids.
struct Simulation::Impl::Carry {
  std::vector<uint64_t> keys;
  std::vector<double> values;  // history_size per key
  // Groups the entries by owner id (a counting sort: no comparisons). Within an owner the
  // order does not matter: a pair or a (particle, wall element) has one entry at most.
  std::vector<uint32_t> owner_start;
  void GroupByOwner(int h, uint32_t id_count) {
    owner_start.assign(size_t{id_count} + 1, 0);
    for (uint64_t k : keys) ++owner_start[(k >> 32) + 1];
    for (size_t i = 0; i < id_count; ++i) owner_start[i + 1] += owner_start[i];
    std::vector<uint32_t> fill(owner_start.begin(), owner_start.end() - 1);
    std::vector<uint64_t> grouped_keys(keys.size());
    std::vector<double> grouped_values(values.size());
    for (size_t k = 0; k < keys.size(); ++k) {
      const uint32_t to = fill[keys[k] >> 32]++;
      grouped_keys[to] = keys[k];
      std::copy_n(values.begin() + k * h, h, grouped_values.begin() + size_t{to} * h);
    }
    keys.swap(grouped_keys);
    values.swap(grouped_values);
  }
  // An owner has a handful of contacts: a short scan of its own entries finds the partner.
  const double* Find(uint32_t owner, uint32_t partner, int h) const {
    for (uint32_t k = owner_start[owner]; k < owner_start[owner + 1]; ++k) {
      if (static_cast<uint32_t>(keys[k]) == partner) return values.data() + size_t{k} * h;
    }
    return nullptr;
  }
};

Simulation::Simulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulation::~Simulation() = default;


absl::StatusOr<std::unique_ptr<Simulation>> Simulation::Create(SimulationConfig config,
                                                               std::vector<ParticleInit> inits) {
  auto sim = std::make_unique<Impl>();
  if (config.max_particles > 0 && static_cast<int64_t>(inits.size()) > config.max_particles) {
    return absl::ResourceExhaustedError(absl::StrFormat(
        "particles: %d initial particles exceed the cap max_particles=%d", inits.size(),
        config.max_particles));
  }
  if (config.materials.empty()) {
    return absl::InvalidArgumentError("materials: at least one material is required");
  }
  const int material_count = static_cast<int>(config.materials.size());
  for (const Material& m : config.materials) {
    if (!(m.density > 0.0 && m.density < 1e5)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "material %s: density=%g must be in (0, 1e5) kg/m^3", m.name, m.density));
    }
    if (!(m.youngs_modulus > 0.0 && m.youngs_modulus <= 1e13)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "material %s: youngs_modulus=%g must be in (0, 1e13] Pa", m.name, m.youngs_modulus));
    }
    if (!(m.poisson_ratio >= 0.0 && m.poisson_ratio < 0.5)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "material %s: poisson_ratio=%g must be in [0, 0.5)", m.name, m.poisson_ratio));
    }
  }
  if (inits.empty()) return absl::InvalidArgumentError("particles: the scene holds no particle");
  double smallest = 1e300, largest = 0.0;
  for (size_t k = 0; k < inits.size(); ++k) {
    const ParticleInit& p = inits[k];
    if (!(p.radius > 0.0 && p.radius < 10.0)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("particle %d: radius=%g must be in (0, 10) m", k, p.radius));
    }
    if (p.material >= material_count) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "particle %d: material=%d must be in [0, %d)", k, p.material, material_count));
    }
    if (!p.position.allFinite() || !p.velocity.allFinite() || !p.angular_velocity.allFinite()) {
      return absl::InvalidArgumentError(absl::StrFormat("particle %d: non-finite state", k));
    }
    smallest = std::min(smallest, p.radius);
    largest = std::max(largest, p.radius);
  }
  for (const Wall& w : config.walls) {
    if (w.material < 0 || w.material >= material_count) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "wall %s: material=%d must be in [0, %d)", w.name, w.material, material_count));
    }
    if (!(w.remove_at >= 0.0)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("wall %s: remove_at=%g must be >= 0 s", w.name, w.remove_at));
    }
  }
  if (config.steps_per_resolved_time < kMinStepsPerResolvedTime) {
    return absl::InvalidArgumentError(
        absl::StrFormat("time step: steps_per_resolved_time=%d must be >= %d",
                        config.steps_per_resolved_time, kMinStepsPerResolvedTime));
  }

  BindContext context;
  context.smallest_radius = smallest;
  context.largest_radius = largest;
  absl::StatusOr<std::unique_ptr<ContactModel>> model =
      ContactModel::Bind(config.model, config.materials, config.overrides, context);
  if (!model.ok()) return model.status();
  sim->model_ = std::move(*model);
  sim->history_size_ = sim->model_->history_size();
  sim->range_ = sim->model_->interaction_range();
  sim->skin_ = config.skin > 0.0 ? config.skin : smallest;  // half the smallest diameter

  // Time step: the shortest stage of the stiffest, lightest impact (PHYSICS.md).
  {
    std::vector<double> min_radius(material_count, 0.0);
    for (const ParticleInit& p : inits) {
      if (min_radius[p.material] == 0.0 || p.radius < min_radius[p.material]) {
        min_radius[p.material] = p.radius;
      }
    }
    TimeStepReport& ts = sim->time_step_;
    ts.resolved_time = 1e300;
    auto probe = [&](int type, bool wall, double ri, double rj, int mi, int mj) {
      NormalEffect::PairProbe pr{type, wall, ri, rj,
                                 SphereMass(ri, config.materials[mi].density),
                                 wall ? 0.0 : SphereMass(rj, config.materials[mj].density)};
      const double t = sim->model_->normal().ResolvedTime(pr);
      if (t < ts.resolved_time) {
        ts.resolved_time = t;
        ts.contact_duration = sim->model_->normal().ContactDuration(pr);
        ts.critical_radius = wall ? ri : std::min(ri, rj);
        ts.critical_is_wall = wall;
      }
    };
    for (int a = 0; a < material_count; ++a) {
      if (min_radius[a] == 0.0) continue;
      for (int b = 0; b < material_count; ++b) {
        if (min_radius[b] != 0.0) probe(a * material_count + b, false, min_radius[a], min_radius[b], a, b);
      }
      for (const Wall& w : config.walls) probe(a * material_count + w.material, true, min_radius[a], 0.0, a, 0);
    }
    ts.stable_time_step = ts.resolved_time / kMinStepsPerResolvedTime;
    if (config.time_step > 0.0) {
      if (config.time_step > ts.stable_time_step && !config.force_time_step) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "time_step=%g s is above the stable %g s (1/%d of the %g s the contact law must "
            "resolve); lower it or set force_time_step",
            config.time_step, ts.stable_time_step, kMinStepsPerResolvedTime, ts.resolved_time));
      }
      ts.time_step = config.time_step;
      ts.forced = config.time_step > ts.stable_time_step;
    } else {
      ts.time_step = ts.resolved_time / config.steps_per_resolved_time;
    }
    sim->dt_ = ts.time_step;
  }

  sim->threads_ = config.threads > 0 ? config.threads : tbb::this_task_arena::max_concurrency();
  sim->arena_ = std::make_unique<tbb::task_arena>(sim->threads_);
  sim->walls_ = config.walls;
  for (uint32_t w = 0; w < sim->walls_.size(); ++w) {
    Wall& wall = sim->walls_[w];
    if (wall.kind == Wall::Kind::kPlane) {
      sim->elements_.push_back({w, kNoTriangle});
    } else {
      if (wall.vertices.empty()) wall.vertices = wall.reference_vertices;
      for (uint32_t t = 0; t < wall.triangles.size(); ++t) sim->elements_.push_back({w, t});
    }
    wall.MoveTo(0.0);
  }
  for (const ParticleInit& p : inits) {
    sim->particles_.Add(p, config.materials[p.material].density, sim->next_id_++);
  }
  sim->config_ = std::move(config);
  sim->arena_->execute([&] {
    sim->Rebuild();
    sim->ComputeForces();
  });
  return std::unique_ptr<Simulation>(new Simulation(std::move(sim)));
}

absl::Status Simulation::Impl::AddParticles(const std::vector<ParticleInit>& inits) {
  const int material_count = static_cast<int>(config_.materials.size());
  if (config_.max_particles > 0 &&
      static_cast<int64_t>(particles_.size() + inits.size()) > config_.max_particles) {
    return absl::ResourceExhaustedError(absl::StrFormat(
        "particles: inserting %d more at t=%.4f s would exceed the cap max_particles=%d "
        "(%d alive)",
        inits.size(), time_, config_.max_particles, particles_.size()));
  }
  for (size_t k = 0; k < inits.size(); ++k) {
    if (!(inits[k].radius > 0.0) || inits[k].material >= material_count) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "inserted particle %d: radius=%g must be > 0 and material=%d in [0, %d)", k,
          inits[k].radius, inits[k].material, material_count));
    }
  }
  for (const ParticleInit& p : inits) {
    particles_.Add(p, config_.materials[p.material].density, next_id_++);
    position_at_build_.push_back(p.position);
  }
  rebuild_requested_ = true;
  return absl::OkStatus();
}

absl::Status Simulation::Impl::Run(int64_t steps) {
  absl::Status status = absl::OkStatus();
  arena_->execute([&] {
    RefreshPositionRadius();
    for (int64_t s = 0; s < steps; ++s) {
      // The opening half kick and drift of the next step ride along with this step's closing
      // kick (one sweep over the particles), except after the last step of the run, so that
      // between runs velocities and positions belong to the same time.
      StepOnce(/*drifted=*/s > 0, /*drift_next=*/s + 1 < steps);
      if (step_ % 64 == 0 || s + 1 == steps) {
        for (size_t k = 0; k < particles_.size(); ++k) {
          if (!particles_.position[k].allFinite() || !particles_.velocity[k].allFinite()) {
            status = absl::InternalError(absl::StrFormat(
                "step %d (t=%g s): particle id %d has a non-finite state; the time step %g s "
                "may be too large for the contact law",
                step_, time_, particles_.id[k], dt_));
            return;
          }
        }
      }
    }
  });
  return status;
}

void Simulation::Impl::StepOnce(bool drifted, bool drift_next) {
  if (!drifted) Drift();
  time_ += dt_;
  ++step_;
  for (Wall& w : walls_) w.MoveTo(time_);
  // Removals wait for the next list build, but never more than 64 steps (a bed at rest
  // would otherwise never rebuild).
  const bool removal_due = any_removal_pending_ && step_ - removal_requested_step_ >= 64;
  if (rebuild_requested_ || removal_due || NeedsRebuild()) Rebuild();
  integrate_ = drift_next ? Integrate::kKickAndDrift : Integrate::kKick;
  ComputeForces();
  integrate_ = Integrate::kNone;
}

void Simulation::Impl::RefreshPositionRadius() {
  const ParticleStore& p = particles_;
  position_radius_.resize(p.size());
  for (size_t k = 0; k < p.size(); ++k) {
    position_radius_[k] << p.position[k], p.radius[k];
  }
}

void Simulation::Impl::Drift() {
  const size_t n = particles_.size();
  chunk_max_displacement_sq_.assign((n + kChunk - 1) / kChunk, 0.0);
  const double half_dt = 0.5 * dt_;
  ParticleStore& p = particles_;
  ForEachChunk(n, [&](size_t chunk, size_t begin, size_t end) {
    double max_sq = 0.0;
    for (size_t k = begin; k < end; ++k) {
      p.velocity[k] += (half_dt * p.inv_mass[k]) * p.force[k];
      p.angular_velocity[k] += (half_dt * p.inv_inertia[k]) * p.torque[k];
      p.position[k] += dt_ * p.velocity[k];
      position_radius_[k].head<3>() = p.position[k];
      max_sq = std::max(max_sq, (p.position[k] - position_at_build_[k]).squaredNorm());
    }
    chunk_max_displacement_sq_[chunk] = max_sq;
  });
}

bool Simulation::Impl::NeedsRebuild() const {
  double particle_sq = 0.0;
  for (double d : chunk_max_displacement_sq_) particle_sq = std::max(particle_sq, d);
  const double particle_move = std::sqrt(particle_sq);
  double wall_move = 0.0;
  for (size_t w = 0; w < walls_.size(); ++w) {
    if (walls_[w].motion.kind == Motion::Kind::kNone || walls_[w].RemovedAt(time_)) continue;
    const auto& before = wall_vertices_at_build_[w];
    for (size_t v = 0; v < before.size(); ++v) {
      wall_move = std::max(wall_move, (walls_[w].vertices[v] - before[v]).norm());
    }
  }
  return 2.0 * particle_move >= skin_ || particle_move + wall_move >= skin_;
}

void Simulation::Impl::RemoveParticles(const std::vector<uint32_t>& ids) {
  for (uint32_t id : ids) {
    if (id >= next_id_) continue;
    if (removal_pending_.size() < next_id_) removal_pending_.resize(next_id_, 0);
    removal_pending_[id] = 1;
    if (!any_removal_pending_) removal_requested_step_ = step_;
    any_removal_pending_ = true;
  }
}

absl::Status Simulation::Impl::SetWallMotion(size_t wall, const Motion& motion) {
  if (wall >= walls_.size()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("wall index %d must be in [0, %d)", wall, walls_.size()));
  }
  Wall& w = walls_[wall];
  if (w.motion.kind != Motion::Kind::kNone && w.motion.start_time < time_) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "wall '%s' has been moving since t=%g s; its motion can no longer change", w.name,
        w.motion.start_time));
  }
  if (motion.start_time < time_) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "wall '%s': motion.start_time=%g s must not be before the current time %g s", w.name,
        motion.start_time, time_));
  }
  w.motion = motion;
  w.MoveTo(time_);
  rebuild_requested_ = true;
  return absl::OkStatus();
}

absl::Status Simulation::Impl::EndShuttleAfterPass(size_t wall, int passes) {
  if (wall >= walls_.size()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("wall index %d must be in [0, %d)", wall, walls_.size()));
  }
  Motion& m = walls_[wall].motion;
  if (m.kind != Motion::Kind::kTranslation || !std::isfinite(m.distance)) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "wall '%s' is not a shuttle (a translation of finite distance)", walls_[wall].name));
  }
  if (passes < 1 || passes > m.passes) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "wall '%s': passes=%d must be in [1, %d], the legs it was set to make",
        walls_[wall].name, passes, m.passes));
  }
  const double next_leg_starts = m.start_time + passes * (m.LegDuration() + m.dwell);
  if (passes < m.passes && time_ > next_leg_starts) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "wall '%s': leg %d began at t=%g s, before now (t=%g s); it can no longer end after "
        "leg %d",
        walls_[wall].name, passes + 1, next_leg_starts, time_, passes));
  }
  m.passes = passes;
  return absl::OkStatus();
}

void Simulation::Impl::RemoveOutsideDomain() {
  if (!config_.domain && !any_removal_pending_) return;
  const Vec3 lo = config_.domain ? config_.domain->first : Vec3::Constant(-1e300);
  const Vec3 hi = config_.domain ? config_.domain->second : Vec3::Constant(1e300);
  const auto pending = [&](uint32_t id) {
    return any_removal_pending_ && id < removal_pending_.size() && removal_pending_[id];
  };
  std::vector<uint32_t> keep;
  keep.reserve(particles_.size());
  for (uint32_t k = 0; k < particles_.size(); ++k) {
    const Vec3& x = particles_.position[k];
    if ((x.array() >= lo.array()).all() && (x.array() <= hi.array()).all() &&
        !pending(particles_.id[k])) {
      keep.push_back(k);
    } else {
      removed_.push_back({particles_.id[k], x, particles_.velocity[k], particles_.mass[k],
                          particles_.size_group[k], time_, particles_.angular_velocity[k],
                          particles_.radius[k], particles_.material[k]});
    }
  }
  if (keep.size() != particles_.size()) particles_.Permute(keep);
  if (any_removal_pending_) {
    std::fill(removal_pending_.begin(), removal_pending_.end(), 0);
    any_removal_pending_ = false;
  }
}

void Simulation::Impl::Rebuild() {
  const auto started = std::chrono::steady_clock::now();
  ++builds_;
  rebuild_requested_ = false;
  const int h = history_size_;
  // Keep the histories of live contacts, keyed by persistent ids.
  Carry pair_carry, wall_carry;
  for (size_t i = 0; i + 1 < pair_start_.size(); ++i) {
    for (uint32_t p = pair_start_[i]; p < pair_start_[i + 1]; ++p) {
      if (!pair_active_[p]) continue;
      pair_carry.keys.push_back(Key(particles_.id[i], particles_.id[pair_j_[p]]));
      pair_carry.values.insert(pair_carry.values.end(), pair_history_.begin() + size_t{p} * h,
                               pair_history_.begin() + size_t{p} * h + h);
    }
  }
  for (size_t i = 0; i + 1 < wall_start_.size(); ++i) {
    for (uint32_t c = wall_start_[i]; c < wall_start_[i + 1]; ++c) {
      if (!wall_active_[c]) continue;
      wall_carry.keys.push_back(Key(particles_.id[i], wall_element_[c]));
      wall_carry.values.insert(wall_carry.values.end(), wall_history_.begin() + size_t{c} * h,
                               wall_history_.begin() + size_t{c} * h + h);
    }
  }
  pair_carry.GroupByOwner(h, next_id_);
  wall_carry.GroupByOwner(h, next_id_);
  const std::vector<bool>& flips = model_->history_flips();

  RemoveOutsideDomain();
  BuildGrid();
  BuildPairs();
  BuildWallCandidates();

  const size_t pairs = pair_j_.size();
  pair_history_.resize(pairs * h);
  pair_active_.resize(pairs);
  const size_t slots = incoming_start_.back();
  slot_active_.assign(slots, 0);
  reaction_force_.resize(slots);
  reaction_torque_.resize(slots);
  const ParticleStore& p = particles_;
  ForEachChunk(p.size(), [&](size_t, size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      for (uint32_t q = pair_start_[i]; q < pair_start_[i + 1]; ++q) {
        double* history = pair_history_.data() + size_t{q} * h;
        const uint32_t owner = p.id[i], partner = p.id[pair_j_[q]];
        if (const double* same = pair_carry.Find(owner, partner, h)) {
          std::copy_n(same, h, history);
          pair_active_[q] = 1;
        } else if (const double* swapped = pair_carry.Find(partner, owner, h)) {
          // The pair changed owner: forces and torques "on the owner" change sign.
          for (int k = 0; k < h; ++k) history[k] = flips[k] ? -swapped[k] : swapped[k];
          pair_active_[q] = 1;
        } else {
          std::fill_n(history, h, 0.0);
          pair_active_[q] = 0;
        }
      }
      for (uint32_t c = wall_start_[i]; c < wall_start_[i + 1]; ++c) {
        if (const double* old = wall_carry.Find(p.id[i], wall_element_[c], h)) {
          std::copy_n(old, h, wall_history_.begin() + size_t{c} * h);
          wall_active_[c] = 1;
        }
      }
    }
  });

  position_at_build_ = particles_.position;
  RefreshPositionRadius();
  wall_vertices_at_build_.resize(walls_.size());
  for (size_t w = 0; w < walls_.size(); ++w) wall_vertices_at_build_[w] = walls_[w].vertices;
  build_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
}

void Simulation::Impl::BuildGrid() {
  ParticleStore& p = particles_;
  const size_t n = p.size();
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  double smallest = 1e300;
  for (size_t k = 0; k < n; ++k) {
    lo = lo.cwiseMin(p.position[k]);
    hi = hi.cwiseMax(p.position[k]);
    smallest = std::min(smallest, p.radius[k]);
  }
  if (n == 0) lo = hi = Vec3::Zero();
  double cell = 2.0 * smallest + range_ + skin_;
  const Vec3 extent = hi - lo;
  const double cap = std::max<double>(4.0 * n, 4096.0);
  for (;;) {
    double cells = 1.0;
    for (int d = 0; d < 3; ++d) cells *= std::floor(extent[d] / cell) + 1.0;
    if (cells <= cap) break;
    cell *= std::max(1.01, std::cbrt(cells / cap));
  }
  cell_size_ = cell;
  grid_origin_ = lo;
  for (int d = 0; d < 3; ++d) grid_dims_[d] = static_cast<int>(std::floor(extent[d] / cell)) + 1;
  const size_t real_cells = size_t(grid_dims_[0]) * grid_dims_[1] * grid_dims_[2];
  // Cells are stored tile by tile, in Morton order inside a tile, so that cells near in
  // space are near in memory along all three axes; the largest tile whose padding keeps
  // the key space within twice the cell count (plus one tile) is taken.
  for (tile_bits_ = 4; tile_bits_ > 0; --tile_bits_) {
    const int edge = 1 << tile_bits_;
    size_t keys = size_t{1} << (3 * tile_bits_);
    for (int d = 0; d < 3; ++d) keys *= (grid_dims_[d] + edge - 1) / edge;
    if (keys <= 2 * real_cells + 4096) break;
  }
  const int edge = 1 << tile_bits_;
  for (int d = 0; d < 3; ++d) tiles_[d] = (grid_dims_[d] + edge - 1) / edge;
  const size_t cells = size_t(tiles_[0]) * tiles_[1] * tiles_[2] << (3 * tile_bits_);

  inv_cell_size_ = 1.0 / cell;
  std::vector<uint32_t> cell_of(n);
  for (size_t k = 0; k < n; ++k) {
    const Vec3& x = p.position[k];
    cell_of[k] = static_cast<uint32_t>(CellKey(CellIndex(x[0], 0), CellIndex(x[1], 1), CellIndex(x[2], 2)));
  }
  // Counting sort by cell: neighbours in space become neighbours in memory.
  cell_start_.assign(cells + 1, 0);
  for (uint32_t c : cell_of) ++cell_start_[c + 1];
  for (size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  std::vector<uint32_t> order(n);
  std::vector<uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (uint32_t k = 0; k < n; ++k) order[fill[cell_of[k]]++] = k;
  p.Permute(order);
  RefreshPositionRadius();
}

// One chunk's pair search: the search runs of the cell its last particle of the smallest
// radius was in, which the next particles of that cell reuse.
struct Simulation::Impl::PartnerSearch {
  double smallest_radius = 0.0;
  int lo[3] = {0, 0, 0}, hi[3] = {-1, -1, -1};
  size_t own_key = SIZE_MAX;
  std::vector<size_t> keys;
  std::vector<std::pair<uint32_t, uint32_t>> runs;  // storage positions [first, second)

  bool Holds(const int (&l)[3], const int (&h)[3], size_t key) const {
    return key == own_key && std::equal(l, l + 3, lo) && std::equal(h, h + 3, hi);
  }
};

// The cells of the block lo..hi stored at or after own_key, as runs of consecutive storage
// positions in ascending order (adjacent cells' particles are adjacent in storage).
void Simulation::Impl::PlanForwardRuns(const int (&lo)[3], const int (&hi)[3], size_t own_key,
                                       PartnerSearch& s) const {
  std::copy(lo, lo + 3, s.lo);
  std::copy(hi, hi + 3, s.hi);
  s.own_key = own_key;
  s.keys.clear();
  for (int z = lo[2]; z <= hi[2]; ++z) {
    for (int y = lo[1]; y <= hi[1]; ++y) {
      for (int x = lo[0]; x <= hi[0]; ++x) {
        const size_t key = CellKey(x, y, z);
        if (key >= own_key) s.keys.push_back(key);
      }
    }
  }
  std::sort(s.keys.begin(), s.keys.end());
  s.runs.clear();
  for (size_t key : s.keys) {
    const uint32_t first = cell_start_[key], last = cell_start_[key + 1];
    if (first == last) continue;
    if (!s.runs.empty() && s.runs.back().second == first) {
      s.runs.back().second = last;
    } else {
      s.runs.emplace_back(first, last);
    }
  }
}

// Particle i's partners, the pairs it owns, appended to js in ascending storage order. The
// owner of a pair is the larger particle, or of two equal ones the earlier in storage (cell)
// order, so a particle of the smallest radius has only equal partners stored after it.
void Simulation::Impl::FindPartners(size_t i, PartnerSearch& s, std::vector<uint32_t>& js) const {
  const Eigen::Vector4d* packed = position_radius_.data();
  const Vec3 xi = packed[i].head<3>();
  const double ri = packed[i][3];
  const double reach = 2.0 * ri + range_ + skin_;
  int lo[3], hi[3];
  for (int d = 0; d < 3; ++d) {
    lo[d] = CellIndex(xi[d] - reach, d);
    hi[d] = CellIndex(xi[d] + reach, d);
  }
  // The cell the particle is stored in: computed exactly as BuildGrid did, or a particle
  // on a cell boundary could skip its own cell and lose its pairs there.
  const size_t own_key = CellKey(CellIndex(xi[0], 0), CellIndex(xi[1], 1), CellIndex(xi[2], 2));
  const auto consider = [&](uint32_t j) {
    const double rj = packed[j][3];
    if (rj > ri || (rj == ri && j <= i)) return;
    const double cut = ri + rj + range_ + skin_;
    if ((xi - packed[j].head<3>()).squaredNorm() < cut * cut) js.push_back(j);
  };
  if (ri == s.smallest_radius) {
    if (!s.Holds(lo, hi, own_key)) PlanForwardRuns(lo, hi, own_key, s);
    for (const auto& [first, last] : s.runs) {
      for (uint32_t j = std::max(first, static_cast<uint32_t>(i) + 1); j < last; ++j) consider(j);
    }
    return;
  }
  const uint32_t* cell_start = cell_start_.data();
  const size_t first = js.size();
  for (int z = lo[2]; z <= hi[2]; ++z) {
    for (int y = lo[1]; y <= hi[1]; ++y) {
      for (int x = lo[0]; x <= hi[0]; ++x) {
        const size_t key = CellKey(x, y, z);
        for (uint32_t j = cell_start[key]; j < cell_start[key + 1]; ++j) consider(j);
      }
    }
  }
  std::sort(js.begin() + first, js.end());
}

void Simulation::Impl::BuildPairs() {
  const ParticleStore& p = particles_;
  const size_t n = p.size();
  const size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::vector<uint32_t>> chunk_j(chunks), chunk_count(chunks);
  double smallest_radius = 1e300;
  for (size_t k = 0; k < n; ++k)
    smallest_radius = std::min(smallest_radius, position_radius_[k][3]);
  ForEachChunk(n, [&](size_t chunk, size_t begin, size_t end) {
    std::vector<uint32_t>& js = chunk_j[chunk];
    std::vector<uint32_t>& counts = chunk_count[chunk];
    counts.assign(end - begin, 0);
    PartnerSearch search;
    search.smallest_radius = smallest_radius;
    for (size_t i = begin; i < end; ++i) {
      const size_t first = js.size();
      FindPartners(i, search, js);
      counts[i - begin] = static_cast<uint32_t>(js.size() - first);
    }
  });
  pair_start_.assign(n + 1, 0);
  for (size_t c = 0; c < chunks; ++c) {
    for (size_t k = 0; k < chunk_count[c].size(); ++k) {
      const size_t i = c * kChunk + k;
      pair_start_[i + 1] = pair_start_[i] + chunk_count[c][k];
    }
  }
  pair_j_.resize(pair_start_[n]);
  ForEachChunk(n, [&](size_t chunk, size_t begin, size_t) {
    std::copy(chunk_j[chunk].begin(), chunk_j[chunk].end(), pair_j_.begin() + pair_start_[begin]);
  });
  // A pair whose partner lies in the owner's chunk hands its reaction over at once; the
  // others leave it in a slot, and slots are numbered partner by partner so that the
  // partners read theirs in one sequential sweep.
  incoming_start_.assign(n + 1, 0);
  reaction_slot_.assign(pair_j_.size(), kNoSlot);
  for (size_t i = 0; i < n; ++i) {
    for (uint32_t q = pair_start_[i]; q < pair_start_[i + 1]; ++q) {
      if (pair_j_[q] / kChunk != i / kChunk) ++incoming_start_[pair_j_[q] + 1];
    }
  }
  incoming_partners_.clear();
  for (size_t k = 0; k < n; ++k) {
    if (incoming_start_[k + 1] > 0) incoming_partners_.push_back(static_cast<uint32_t>(k));
    incoming_start_[k + 1] += incoming_start_[k];
  }
  std::vector<uint32_t> fill(incoming_start_.begin(), incoming_start_.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    for (uint32_t q = pair_start_[i]; q < pair_start_[i + 1]; ++q) {
      const uint32_t j = pair_j_[q];
      if (j / kChunk != i / kChunk) reaction_slot_[q] = fill[j]++;
    }
  }
}

void Simulation::Impl::BuildWallCandidates() {
  const ParticleStore& p = particles_;
  const size_t n = p.size();
  double largest = 0.0;
  for (size_t k = 0; k < n; ++k) largest = std::max(largest, p.radius[k]);
  const double margin = range_ + skin_;
  const size_t element_count = elements_.size();
  const size_t element_chunks = (element_count + 63) / 64;
  std::vector<std::vector<uint64_t>> found(element_chunks);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, element_chunks, 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t chunk = r.begin(); chunk != r.end(); ++chunk) {
      std::vector<uint64_t>& out = found[chunk];
      for (size_t e = chunk * 64; e < std::min(element_count, (chunk + 1) * 64); ++e) {
        const WallElement& el = elements_[e];
        const Wall& w = walls_[el.wall];
        if (w.RemovedAt(time_)) continue;
        if (el.triangle == kNoTriangle) {
          for (uint32_t k = 0; k < n; ++k) {
            if ((p.position[k] - w.plane_point).dot(w.plane_normal) < p.radius[k] + margin) {
              out.push_back(Key(k, static_cast<uint32_t>(e)));
            }
          }
          continue;
        }
        const auto& t = w.triangles[el.triangle];
        const Vec3& a = w.vertices[t[0]];
        const Vec3& b = w.vertices[t[1]];
        const Vec3& c = w.vertices[t[2]];
        const Vec3 box_lo = a.cwiseMin(b).cwiseMin(c) - Vec3::Constant(largest + margin);
        const Vec3 box_hi = a.cwiseMax(b).cwiseMax(c) + Vec3::Constant(largest + margin);
        int lo[3], hi[3];
        bool outside = false;
        for (int d = 0; d < 3; ++d) {
          if (CellCoordinate(box_hi[d], d) < 0 || CellCoordinate(box_lo[d], d) > grid_dims_[d] - 1) {
            outside = true;
          }
          lo[d] = CellIndex(box_lo[d], d);
          hi[d] = CellIndex(box_hi[d], d);
        }
        if (outside) continue;
        for (int z = lo[2]; z <= hi[2]; ++z) {
          for (int y = lo[1]; y <= hi[1]; ++y) {
            for (int x = lo[0]; x <= hi[0]; ++x) {
              const size_t key = CellKey(x, y, z);
              for (uint32_t k = cell_start_[key]; k < cell_start_[key + 1]; ++k) {
                const double reach = p.radius[k] + margin;
                const Vec3 q = ClosestPointOnTriangle(p.position[k], a, b, c).point;
                if ((p.position[k] - q).squaredNorm() < reach * reach) {
                  out.push_back(Key(k, static_cast<uint32_t>(e)));
                }
              }
            }
          }
        }
      }
    }
  });
  std::vector<uint64_t> all;
  for (const auto& f : found) all.insert(all.end(), f.begin(), f.end());
  std::sort(all.begin(), all.end());
  wall_start_.assign(n + 1, 0);
  wall_element_.resize(all.size());
  for (size_t k = 0; k < all.size(); ++k) {
    ++wall_start_[(all[k] >> 32) + 1];
    wall_element_[k] = static_cast<uint32_t>(all[k] & 0xffffffffu);
  }
  for (size_t k = 0; k < n; ++k) wall_start_[k + 1] += wall_start_[k];
  wall_history_.assign(all.size() * history_size_, 0.0);
  wall_active_.assign(all.size(), 0);
}

namespace {
// The torques a pair contact puts on its two particles: the rolling torque minus
// lever_i (n x ft) on i, its opposite minus lever_j (n x ft) on j. Component by component,
// in the order Eigen's vector expressions round (the results are bit-identical to them):
// g++ 12 built the vector form's n x ft in a stack slot with two 8-byte stores and read it
// back with a 16-byte load, a failed store-to-load forwarding that took half of this loop's
// time in a lab test (docs/performance.md, "Store-to-load forwarding").
inline void PairTorques(const Vec3& n, const Vec3& ft, const Vec3& rolling, double lever_i,
                        double lever_j, Vec3& torque_i, Vec3& torque_j) {
  const Vec3 c = Cross(n, ft);
  for (int d = 0; d < 3; ++d) {
    torque_i[d] = rolling[d] - lever_i * c[d];
    torque_j[d] = -rolling[d] - lever_j * c[d];
  }
}
}  // namespace

void Simulation::Impl::FlushPairBlock(ContactBlock& b, const uint32_t* owner,
                                      const uint32_t* partner, const uint32_t* pair,
                                      double& energy, int64_t& touching) {
  model_->ComputeBlock(b, false);
  ParticleStore& p = particles_;
  for (int k = 0; k < b.count; ++k) {
    const uint32_t i = owner[k];
    const Vec3 force =
        (b.normal_force[k] + b.adhesion_force[k]) * b.normal[k] + b.tangential_force[k];
    p.force[i] += force;
    Vec3 torque_i, torque_j;
    PairTorques(b.normal[k], b.tangential_force[k], b.rolling_torque[k], b.lever_i[k], b.lever_j[k],
                torque_i, torque_j);
    p.torque[i] += torque_i;
    const uint32_t slot = reaction_slot_[pair[k]];
    if (config_.track_contact_forces) {
      // A partner in another chunk gets its share from the reaction slot, in the second pass.
      const double magnitude = force.norm();
      contact_force_sum_[i] += magnitude;
      if (slot == kNoSlot) contact_force_sum_[partner[k]] += magnitude;
    }
    if (slot == kNoSlot) {
      p.force[partner[k]] -= force;
      p.torque[partner[k]] += torque_j;
    } else {
      reaction_force_[slot] = -force;
      reaction_torque_[slot] = torque_j;
      slot_active_[slot] = 1;
    }
    touching += b.overlap[k] > 0.0;
    if (b.compute_energy) energy += b.elastic_energy[k];
  }
  b.count = 0;
}

void Simulation::Impl::FlushWallBlock(ContactBlock& b, const uint32_t* owner, double& energy,
                                      int64_t& touching) {
  model_->ComputeBlock(b, true);
  ParticleStore& p = particles_;
  for (int k = 0; k < b.count; ++k) {
    const Vec3& n = b.normal[k];
    const Vec3& ft = b.tangential_force[k];
    const uint32_t i = owner[k];
    p.force[i] += (b.normal_force[k] + b.adhesion_force[k]) * n + ft;
    p.torque[i] += b.rolling_torque[k] - b.lever_i[k] * n.cross(ft);
    if (config_.track_contact_forces) {
      contact_force_sum_[i] += ((b.normal_force[k] + b.adhesion_force[k]) * n + ft).norm();
    }
    touching += b.overlap[k] > 0.0;
    if (b.compute_energy) energy += b.elastic_energy[k];
  }
  b.count = 0;
}

// What one chunk's contact pass accumulates: its pair and wall blocks, the particle (and
// partner, and neighbour-list entry) behind each block entry, and the chunk's sums.
struct Simulation::Impl::ChunkPass {
  ContactBlock& pairs;
  ContactBlock& walls;
  uint32_t pair_owner[kBlockCapacity], pair_partner[kBlockCapacity], pair_index[kBlockCapacity];
  uint32_t wall_owner[kBlockCapacity];
  double energy = 0.0;
  int64_t touching_pp = 0, touching_pw = 0;
};

// Particle i's contacts with its neighbour-list partners, gathered into the chunk's pair
// block (flushed whenever it fills); pairs that have parted lose their history.
void Simulation::Impl::GatherPairContacts(size_t i, ChunkPass& pass) {
  ParticleStore& p = particles_;
  ContactBlock& pb = pass.pairs;
  const int h = history_size_;
  const int material_count = static_cast<int>(config_.materials.size());
  // Locals, not members: stores through uint8_t flags may alias anything, and would
  // otherwise force a reload of every array pointer in the loop.
  const uint32_t* pair_start = pair_start_.data();
  const uint32_t* pair_j = pair_j_.data();
  const Eigen::Vector4d* packed = position_radius_.data();
  uint8_t* pair_active = pair_active_.data();
  const uint32_t pair_count = static_cast<uint32_t>(pair_j_.size());
  double* pair_history = pair_history_.data();
  const double range = range_;
  const Vec3& xi = p.position[i];
  const Vec3& vi = p.velocity[i];
  const Vec3& wi = p.angular_velocity[i];
  const double ri = p.radius[i];
  const int type_row = p.material[i] * material_count;
  const uint32_t q_end = pair_start[i + 1];
  for (uint32_t q = pair_start[i]; q < q_end; ++q) {
    // The partner's position is the one load of the loop that misses the cache.
    // Pairs of consecutive owners are contiguous: look 8 pairs ahead across owners.
    __builtin_prefetch(&packed[pair_j[q + 8 < pair_count ? q + 8 : q]]);
    const uint32_t j = pair_j[q];
    const Eigen::Vector4d& partner = packed[j];
    const Vec3 d = xi - partner.head<3>();
    const double rj = partner[3];
    const double reach = ri + rj + range;
    const double dist_sq = d.squaredNorm();
    if (dist_sq >= reach * reach) {
      if (pair_active[q]) {
        std::fill_n(pair_history + size_t{q} * h, h, 0.0);
        pair_active[q] = 0;
        if (reaction_slot_[q] != kNoSlot) slot_active_[reaction_slot_[q]] = 0;
      }
      continue;
    }
    pair_active[q] = 1;
    const int k = pb.count++;
    const double dist = std::sqrt(dist_sq);
    const Vec3 nrm = d / dist;
    const double s = ri + rj - dist;
    const double lever_i = ri - 0.5 * s, lever_j = rj - 0.5 * s;
    const Vec3 v_rel = vi - p.velocity[j];
    const double v_n = v_rel.dot(nrm);
    const Vec3& wj = p.angular_velocity[j];
    const Vec3 w_rel = wi - wj;
    pb.pair_type[k] = static_cast<uint16_t>(type_row + p.material[j]);
    pb.is_wall[k] = false;
    pb.overlap[k] = s;
    pb.normal[k] = nrm;
    pb.normal_velocity[k] = v_n;
    pb.tangential_velocity[k] = v_rel - v_n * nrm - (lever_i * wi + lever_j * wj).cross(nrm);
    pb.rolling_velocity[k] = w_rel - w_rel.dot(nrm) * nrm;
    pb.radius_i[k] = ri;
    pb.radius_j[k] = rj;
    pb.mass_i[k] = p.mass[i];
    pb.mass_j[k] = p.mass[j];
    pb.reduced_radius[k] = ri * rj / (ri + rj);
    pb.reduced_mass[k] = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
    pb.reduced_inertia[k] = p.inertia[i] * p.inertia[j] / (p.inertia[i] + p.inertia[j]);
    pb.lever_i[k] = lever_i;
    pb.lever_j[k] = lever_j;
    pb.history[k] = pair_history + size_t{q} * h;
    pass.pair_owner[k] = static_cast<uint32_t>(i);
    pass.pair_partner[k] = j;
    pass.pair_index[k] = q;
    if (pb.count == kBlockCapacity) {
      FlushPairBlock(pb, pass.pair_owner, pass.pair_partner, pass.pair_index, pass.energy,
                     pass.touching_pp);
    }
  }
}

// Ends the contacts of wall candidates [c, c_end): their history goes.
void Simulation::Impl::EndWallContacts(uint32_t c, uint32_t c_end) {
  const int h = history_size_;
  for (uint32_t cand = c; cand < c_end; ++cand) {
    if (!wall_active_[cand]) continue;
    std::fill_n(wall_history_.begin() + size_t{cand} * h, h, 0.0);
    wall_active_[cand] = 0;
  }
}

// Particle i's wall contacts, one wall at a time so that a mesh's features can be
// reconciled (ReconcileMeshHits), gathered into the chunk's wall block.
void Simulation::Impl::GatherWallContacts(size_t i, ChunkPass& pass) {
  ParticleStore& p = particles_;
  ContactBlock& wb = pass.walls;
  const int h = history_size_;
  const Vec3& xi = p.position[i];
  const Vec3& vi = p.velocity[i];
  const Vec3& wi = p.angular_velocity[i];
  const double ri = p.radius[i];
  const int type_row = p.material[i] * static_cast<int>(config_.materials.size());
  MeshHit hits[16];
  int accepted[16];
  uint32_t c = wall_start_[i];
  const uint32_t c_end = wall_start_[i + 1];
  while (c < c_end) {
    const uint32_t wall_index = elements_[wall_element_[c]].wall;
    const Wall& w = walls_[wall_index];
    int hit_count = 0;
    uint32_t group_end = c;
    while (group_end < c_end && elements_[wall_element_[group_end]].wall == wall_index) ++group_end;
    if (w.RemovedAt(time_)) {
      EndWallContacts(c, group_end);  // gone since the last list build
      c = group_end;
      continue;
    }
    for (uint32_t cand = c; cand < group_end; ++cand) {
      const WallElement& el = elements_[wall_element_[cand]];
      MeshHit hit;
      if (el.triangle == kNoTriangle) {
        hit.distance = (xi - w.plane_point).dot(w.plane_normal);
        hit.normal = w.plane_normal;
        hit.point = xi - hit.distance * w.plane_normal;
        hit.feature = Feature::kFace;
      } else {
        const auto& t = w.triangles[el.triangle];
        const ClosestPoint cp = ClosestPointOnTriangle(xi, w.vertices[t[0]], w.vertices[t[1]], w.vertices[t[2]]);
        hit.point = cp.point;
        hit.feature = cp.feature;
        hit.normal = xi - cp.point;  // the offset: divided by the distance once in range
        hit.distance = hit.normal.norm();
      }
      hit.candidate = cand;
      if (hit.distance - ri < range_ && hit_count < 16) {
        if (el.triangle != kNoTriangle) {
          hit.normal = hit.distance > 0.0 ? Vec3(hit.normal / hit.distance) : Vec3::UnitZ();
        }
        hits[hit_count++] = hit;
      } else if (wall_active_[cand]) {
        EndWallContacts(cand, cand + 1);
      }
    }
    const int accepted_count = ReconcileMeshHits(hits, hit_count, 1e-6 * ri, h,
                                                 wall_history_.data(), wall_active_.data(),
                                                 accepted);
    for (int a = 0; a < accepted_count; ++a) {
      const MeshHit& hit = hits[accepted[a]];
      const int b = wb.count++;
      const double s = ri - hit.distance;
      const double lever = ri - 0.5 * s;
      const Vec3 v_rel = vi - w.PointVelocity(hit.point);
      const double v_n = v_rel.dot(hit.normal);
      const Vec3 w_rel = wi - w.angular_velocity;
      wb.pair_type[b] = static_cast<uint16_t>(type_row + w.material);
      wb.is_wall[b] = true;
      wb.overlap[b] = s;
      wb.normal[b] = hit.normal;
      wb.normal_velocity[b] = v_n;
      wb.tangential_velocity[b] = v_rel - v_n * hit.normal - lever * wi.cross(hit.normal);
      wb.rolling_velocity[b] = w_rel - w_rel.dot(hit.normal) * hit.normal;
      wb.radius_i[b] = wb.radius_j[b] = ri;
      wb.mass_i[b] = p.mass[i];
      wb.mass_j[b] = 0.0;
      wb.reduced_radius[b] = ri;
      wb.reduced_mass[b] = p.mass[i];
      wb.reduced_inertia[b] = p.inertia[i];
      wb.lever_i[b] = lever;
      wb.lever_j[b] = 0.0;
      wb.history[b] = wall_history_.data() + size_t{hit.candidate} * h;
      pass.wall_owner[b] = static_cast<uint32_t>(i);
      if (wb.count == kBlockCapacity) FlushWallBlock(wb, pass.wall_owner, pass.energy, pass.touching_pw);
    }
    c = group_end;
  }
}

// The second pass over a chunk: reactions on the partners, then body forces, in a fixed
// order per particle; then the closing half kick of velocity Verlet (and, when the next
// step's drift is fused in, the opening kick and the drift), while the particle is in cache.
void Simulation::Impl::FinishForcesAndKick(size_t chunk, size_t begin, size_t end) {
  ParticleStore& p = particles_;
  // Only the chunk's partners that have slots: most have none, and a sweep over every
  // particle's (empty) slot range cost a quarter of this function on bench20k.
  const auto first = std::lower_bound(incoming_partners_.begin(), incoming_partners_.end(), begin);
  for (auto partner = first; partner != incoming_partners_.end() && *partner < end; ++partner) {
    const uint32_t j = *partner;
    for (uint32_t slot = incoming_start_[j]; slot < incoming_start_[j + 1]; ++slot) {
      if (!slot_active_[slot]) continue;
      p.force[j] += reaction_force_[slot];
      p.torque[j] += reaction_torque_[slot];
      if (config_.track_contact_forces) contact_force_sum_[j] += reaction_force_[slot].norm();
    }
  }
  for (const auto& effect : model_->body_effects()) effect->AddForces(p, begin, end, p.force.data());
  const Integrate integrate = integrate_;
  if (integrate == Integrate::kNone) return;
  // The kicks and the drift run over the chunk's coordinates as one row of doubles (x, y,
  // z of each particle in turn), loops the compiler vectorises; a particle's factor is
  // spread over its three coordinates first. The same products and sums as per particle.
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "a row of Vec3 is a row of doubles");
  const size_t coordinates = 3 * (end - begin);
  alignas(64) double mass_step[3 * kChunk], inertia_step[3 * kChunk];
  const double half_dt = 0.5 * dt_;
  for (size_t k = begin; k < end; ++k) {
    const double a = half_dt * p.inv_mass[k], b = half_dt * p.inv_inertia[k];
    double* ma = mass_step + 3 * (k - begin);
    double* ib = inertia_step + 3 * (k - begin);
    ma[0] = ma[1] = ma[2] = a;
    ib[0] = ib[1] = ib[2] = b;
  }
  double* __restrict velocity = (p.velocity.data() + begin)->data();
  double* __restrict spin = (p.angular_velocity.data() + begin)->data();
  const double* __restrict force = (p.force.data() + begin)->data();
  const double* __restrict torque = (p.torque.data() + begin)->data();
  if (integrate == Integrate::kKick) {
    for (size_t m = 0; m < coordinates; ++m) {
      velocity[m] += mass_step[m] * force[m];
      spin[m] += inertia_step[m] * torque[m];
    }
    return;
  }
  double* __restrict position = (p.position.data() + begin)->data();
  const double dt = dt_;
  for (size_t m = 0; m < coordinates; ++m) {  // the closing half kick, the opening one, the drift
    velocity[m] += mass_step[m] * force[m];
    spin[m] += inertia_step[m] * torque[m];
    velocity[m] += mass_step[m] * force[m];
    spin[m] += inertia_step[m] * torque[m];
    position[m] += dt * velocity[m];
  }
  const Vec3* at_build = position_at_build_.data();
  Eigen::Vector4d* packed = position_radius_.data();
  double max_sq = 0.0;
  for (size_t k = begin; k < end; ++k) {
    packed[k].head<3>() = p.position[k];
    max_sq = std::max(max_sq, (p.position[k] - at_build[k]).squaredNorm());
  }
  chunk_max_displacement_sq_[chunk] = max_sq;
}

void Simulation::Impl::ComputeForces() {
  ParticleStore& p = particles_;
  const size_t n = p.size();
  const size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<double> chunk_energy(chunks, 0.0);
  std::vector<int64_t> chunk_pp(chunks, 0), chunk_pw(chunks, 0);
  if (config_.track_contact_forces) contact_force_sum_.assign(n, 0.0);

  ForEachChunk(n, [&](size_t chunk, size_t begin, size_t end) {
    ChunkPass pass{pair_blocks_.local(), wall_blocks_.local()};
    for (ContactBlock* block : {&pass.pairs, &pass.walls}) {
      block->count = 0;
      block->dt = dt_;
      block->compute_energy = track_energy_;
    }
    for (size_t i = begin; i < end; ++i) {
      p.force[i] = p.external_force[i];
      p.torque[i].setZero();
    }
    // A particle without candidates is skipped here, not inside the gathers: most have no
    // wall within reach, and the wall gather's set-up alone (its frame, a dozen member
    // loads, the pair-type row) was 18 % of a bench20k step.
    const uint32_t* pair_start = pair_start_.data();
    const uint32_t* wall_start = wall_start_.data();
    for (size_t i = begin; i < end; ++i) {
      if (pair_start[i] != pair_start[i + 1]) GatherPairContacts(i, pass);
      if (wall_start[i] != wall_start[i + 1]) GatherWallContacts(i, pass);
    }
    if (pass.pairs.count > 0) {
      FlushPairBlock(pass.pairs, pass.pair_owner, pass.pair_partner, pass.pair_index, pass.energy,
                     pass.touching_pp);
    }
    if (pass.walls.count > 0) FlushWallBlock(pass.walls, pass.wall_owner, pass.energy, pass.touching_pw);
    chunk_energy[chunk] = pass.energy;
    chunk_pp[chunk] = pass.touching_pp;
    chunk_pw[chunk] = pass.touching_pw;
  });

  if (integrate_ == Integrate::kKickAndDrift) chunk_max_displacement_sq_.assign(chunks, 0.0);
  ForEachChunk(n, [&](size_t chunk, size_t begin, size_t end) { FinishForcesAndKick(chunk, begin, end); });

  // Fixed-order sums over chunks.
  contacts_ = {};
  elastic_energy_ = 0.0;
  for (size_t c = 0; c < chunks; ++c) {
    contacts_.particle_particle += chunk_pp[c];
    contacts_.particle_wall += chunk_pw[c];
    elastic_energy_ += chunk_energy[c];
  }
}

EnergyReport Simulation::Impl::Energies() const {
  EnergyReport e;
  const ParticleStore& p = particles_;
  for (size_t k = 0; k < p.size(); ++k) {
    e.translational += 0.5 * p.mass[k] * p.velocity[k].squaredNorm();
    if (p.inv_inertia[k] > 0.0) e.rotational += 0.5 * p.inertia[k] * p.angular_velocity[k].squaredNorm();
    for (const auto& effect : model_->body_effects()) e.potential += effect->PotentialEnergy(p, k);
  }
  e.elastic = elastic_energy_;
  return e;
}

// The interface: one forward per call.
absl::Status Simulation::Run(int64_t steps) { return impl_->Run(steps); }
absl::Status Simulation::AddParticles(const std::vector<ParticleInit>& particles) {
  return impl_->AddParticles(particles);
}
void Simulation::RemoveParticles(const std::vector<uint32_t>& ids) { impl_->RemoveParticles(ids); }
void Simulation::ClearRemoved() { impl_->removed_.clear(); }
absl::Status Simulation::SetWallMotion(size_t wall, const Motion& motion) {
  return impl_->SetWallMotion(wall, motion);
}
absl::Status Simulation::EndShuttleAfterPass(size_t wall, int passes) {
  return impl_->EndShuttleAfterPass(wall, passes);
}
double Simulation::time() const { return impl_->time_; }
int64_t Simulation::step_count() const { return impl_->step_; }
const TimeStepReport& Simulation::time_step() const { return impl_->time_step_; }
int64_t Simulation::neighbour_builds() const { return impl_->builds_; }
double Simulation::neighbour_build_seconds() const { return impl_->build_seconds_; }
const ParticleStore& Simulation::particles() const { return impl_->particles_; }
ParticleStore& Simulation::mutable_particles() { return impl_->particles_; }
const std::vector<Wall>& Simulation::walls() const { return impl_->walls_; }
const std::vector<Material>& Simulation::materials() const { return impl_->config_.materials; }
const std::vector<RemovedParticle>& Simulation::removed() const { return impl_->removed_; }
const std::vector<double>& Simulation::contact_force_sums() const {
  return impl_->contact_force_sum_;
}
bool Simulation::tracks_contact_forces() const { return impl_->config_.track_contact_forces; }
const ContactModel& Simulation::model() const { return *impl_->model_; }
double Simulation::skin() const { return impl_->skin_; }
int Simulation::threads() const { return impl_->threads_; }
EnergyReport Simulation::Energies() const { return impl_->Energies(); }
void Simulation::TrackElasticEnergy(bool on) { impl_->track_energy_ = on; }
ContactCounts Simulation::contacts() const { return impl_->contacts_; }
size_t Simulation::neighbour_pairs() const { return impl_->pair_j_.size(); }

}  // namespace dem
