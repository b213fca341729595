#pragma once
// Private to the engine: only dem/simulation*.cpp include this. Simulation::Impl holds the
// state, the neighbour lists and the chunk passes behind dem/simulation.h's interface; its
// methods do the work, and the per-contact loops run inside them (no indirection there).
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/StdVector>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>

#include "absl/status/status.h"
#include "dem/contact_model.h"
#include "dem/material.h"
#include "dem/particles.h"
#include "dem/simulation.h"
#include "dem/walls.h"

namespace dem {

struct Simulation::Impl {
  // What Simulation's public methods forward to.
  absl::Status Run(int64_t steps);
  absl::Status AddParticles(const std::vector<ParticleInit>& particles);
  void RemoveParticles(const std::vector<uint32_t>& ids);
  absl::Status SetWallMotion(size_t wall, const Motion& motion);
  absl::Status EndShuttleAfterPass(size_t wall, int passes);
  EnergyReport Energies() const;

  void StepOnce(bool drifted, bool drift_next);
  void Drift();
  void ComputeForces();
  struct ChunkPass;  // one chunk's contact blocks, their owners and its sums
  // Inlined into the chunk loop: called once a particle, their set-up (the frame, the
  // member loads) was a quarter of the pair gather's time on bench20k.
  [[gnu::always_inline]] inline void GatherPairContacts(size_t i, ChunkPass& pass);
  [[gnu::always_inline]] inline void GatherWallContacts(size_t i, ChunkPass& pass);
  void EndWallContacts(uint32_t candidate, uint32_t candidate_end);
  void FinishForcesAndKick(size_t chunk, size_t begin, size_t end);
  bool NeedsRebuild() const;
  void Rebuild();
  void BuildGrid();
  void BuildPairs();
  struct PartnerSearch;
  void FindPartners(size_t i, PartnerSearch& search, std::vector<uint32_t>& js) const;
  void PlanForwardRuns(const int (&lo)[3], const int (&hi)[3], size_t own_key,
                       PartnerSearch& search) const;
  void BuildWallCandidates();
  void RemoveOutsideDomain();
  struct Carry;
  void FlushPairBlock(ContactBlock& block, const uint32_t* owner, const uint32_t* partner,
                      const uint32_t* pair, double& energy, int64_t& touching);
  // The one rule by which a coordinate along an axis falls into a cell (unclamped, as a
  // double so that far-away points do not overflow an int), and the cell index clamped to
  // the grid. Every cell computation goes through these, so a point on a cell boundary is
  // put in the same cell by the sort and by the pair search.
  double CellCoordinate(double x, int axis) const {
    return std::floor((x - grid_origin_[axis]) * inv_cell_size_);
  }
  int CellIndex(double x, int axis) const {
    return static_cast<int>(std::clamp(CellCoordinate(x, axis), 0.0, double(grid_dims_[axis] - 1)));
  }
  // Storage key of a cell: tile by tile, Morton order inside a tile.
  size_t CellKey(int x, int y, int z) const {
    const int mask = (1 << tile_bits_) - 1;
    const size_t tile = (size_t(z >> tile_bits_) * tiles_[1] + (y >> tile_bits_)) * tiles_[0] +
                        (x >> tile_bits_);
    return (tile << (3 * tile_bits_)) + (Spread(x & mask) | Spread(y & mask) << 1 | Spread(z & mask) << 2);
  }
  static uint32_t Spread(uint32_t v) {  // low 4 bits to every third bit
    v = (v | (v << 4)) & 0x0C3u;
    return (v | (v << 2)) & 0x249u;
  }
  void RefreshPositionRadius();
  void FlushWallBlock(ContactBlock& block, const uint32_t* owner, double& energy,
                      int64_t& touching);

  SimulationConfig config_;
  std::unique_ptr<ContactModel> model_;
  std::unique_ptr<tbb::task_arena> arena_;
  int threads_ = 1;
  ParticleStore particles_;
  std::vector<Wall> walls_;
  std::vector<double> wall_material_youngs_;
  std::vector<RemovedParticle> removed_;
  std::vector<uint8_t> removal_pending_;  // by persistent id
  bool any_removal_pending_ = false;
  int64_t removal_requested_step_ = 0;
  uint32_t next_id_ = 0;
  TimeStepReport time_step_;
  double dt_ = 0.0, time_ = 0.0, skin_ = 0.0, range_ = 0.0;
  int64_t step_ = 0, builds_ = 0;
  double build_seconds_ = 0.0;
  bool rebuild_requested_ = true;
  bool track_energy_ = false;
  double elastic_energy_ = 0.0;
  ContactCounts contacts_;
  int history_size_ = 0;

  // Linked cells over the particles' bounding box (particles are stored in cell order).
  Vec3 grid_origin_ = Vec3::Zero();
  double cell_size_ = 1.0, inv_cell_size_ = 1.0;
  int grid_dims_[3] = {1, 1, 1};
  int tiles_[3] = {1, 1, 1};
  int tile_bits_ = 0;
  std::vector<uint32_t> cell_start_;

  // Half neighbour list in CSR form by owner i; the partner j is never larger than i.
  std::vector<uint32_t> pair_start_, pair_j_;
  std::vector<double> pair_history_;
  std::vector<uint8_t> pair_active_;
  // Reactions of pairs whose partner lies in another chunk, in slots ordered by partner.
  std::vector<uint32_t> reaction_slot_;  // per pair; kNoSlot when handed over at once
  std::vector<uint32_t> incoming_start_;  // per partner: its first slot
  std::vector<uint32_t> incoming_partners_;  // the particles with a slot, ascending
  std::vector<uint8_t> slot_active_;
  std::vector<Vec3> reaction_force_, reaction_torque_;
  std::vector<double> contact_force_sum_;  // by storage index; see contact_force_sums()

  // Wall elements (a plane, or one triangle of a mesh) and per-particle candidates.
  struct WallElement {
    uint32_t wall;
    uint32_t triangle;  // UINT32_MAX for a plane
  };
  std::vector<WallElement> elements_;
  std::vector<uint32_t> wall_start_, wall_element_;
  std::vector<double> wall_history_;
  std::vector<uint8_t> wall_active_;

  std::vector<Vec3> position_at_build_;
  std::vector<std::vector<Vec3>> wall_vertices_at_build_;
  std::vector<double> chunk_max_displacement_sq_;
  tbb::enumerable_thread_specific<ContactBlock> pair_blocks_, wall_blocks_;
  // What the force pass does after the forces: nothing, the closing half kick, or that and
  // the opening half kick and drift of the next step.
  enum class Integrate { kNone, kKick, kKickAndDrift };
  Integrate integrate_ = Integrate::kNone;
  // Positions and radii packed together: the pair loop's one cache line per partner.
  std::vector<Eigen::Vector4d, Eigen::aligned_allocator<Eigen::Vector4d>> position_radius_;
};

}  // namespace dem
