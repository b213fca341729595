#pragma once
// Particle and wall state files. Every writer writes a temporary file next to the
// target and renames it into place, so a reader never sees a half-written file.
// The arrays of the .vtu files are listed in docs/cutter.md ("ParaView output") and
// docs/scene-format.md.
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "dem/io/vtk_format.h"
#include "dem/simulation.h"

namespace dem {

// CSV, one row per particle sorted by persistent id:
// id,size_group,material,radius_m,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,time_s
// (time_s: the simulation time of the state, the same on every row).
// Numbers are printed in their shortest round-trip form, so equal states give equal files.
absl::Status WriteParticlesCsv(const Simulation& sim, const std::string& path);

// The `fate` point array: what a scenario has decided about each particle. The cutter
// writes it; its `fate_names` field data lists the names by value.
enum class ParticleFate : int32_t {
  kInFlight = 0,  // simulated, not tallied: on the belt, falling, or passing outside a cut
  kLot = 1,       // simulated, counted in the lot (crossed the lip plane during a cut)
  kSample = 2,    // in the sample: taken into the receptacle, or still draining at the end
  kHeld = 3,      // in the sample, at rest in the cutter body at the end (sample_held_count)
  kReject = 4,    // fell past the cutter
  kLeft = 5,      // left the domain elsewhere (spilled over the belt or the flap)
};
inline constexpr int kParticleFateCount = 6;
const char* ParticleFateName(ParticleFate fate);  // "in_flight", "lot", ...

struct ParticleTally {
  ParticleFate fate = ParticleFate::kInFlight;
  bool in_lot = false;  // counted in the lot, whatever became of it since
};

// A particle a scenario took out of the simulation, drawn where it wants it shown.
struct RetiredParticle {
  uint32_t id = 0;
  uint8_t size_group = 0;
  uint16_t material = 0;
  double radius = 0.0;
  Vec3 position = Vec3::Zero();                                   // where to draw it
  Vec3 velocity = Vec3::Zero(), angular_velocity = Vec3::Zero();  // as when taken out
  ParticleTally tally;
};

// What a scenario knows of its particles that the simulation does not. Each part left
// empty leaves its arrays out.
struct ParticleFrameExtras {
  // By persistent id, for every simulated particle: the `fate` and `in_lot` arrays.
  std::function<ParticleTally(uint32_t id)> tally;
  // The ore's diameter of each size group (mm, the user's size before any scaling): the
  // `ore_diameter_mm` array.
  std::vector<double> ore_diameter_mm;
  // Particles no longer simulated, written after the simulated ones with `retired` = 1
  // (and the `retired` array is written, all 0, even when there are none yet).
  const std::vector<RetiredParticle>* retired = nullptr;
};

// VTK XML UnstructuredGrid (.vtu) of VTK_VERTEX cells, one per particle (simulated ones
// sorted by id, then the retired ones), with point data id, size_group (the default
// colouring), material, radius, diameter, velocity (vector), speed, angular_velocity
// (vector, rad/s), contact_force_sum_N (when the simulation tracks contact forces) and
// the extras' arrays. In ParaView, show it with the "Point Gaussian" representation
// scaled by radius to see spheres.
absl::Status WriteParticlesVtu(const Simulation& sim, const std::string& path,
                               VtkFormat format = VtkFormat::kAscii,
                               const ParticleFrameExtras& extras = {});

// .vtu of every mesh wall's triangles at the current time (VTK_TRIANGLE), cell data
// `wall` = index of the wall in the scene and `part` = index of the named piece it was
// built from (a cutter's lips, bottom, receptacle), with field data `wall_names` and
// `part_names` (VTK String arrays) giving their names. Infinite planes are not drawn
// (they keep their index and name).
absl::Status WriteWallsVtu(const Simulation& sim, const std::string& path,
                           VtkFormat format = VtkFormat::kAscii);

// Writes `contents` to `path` through a temporary file and a rename.
absl::Status WriteFileAtomically(const std::string& path, const std::string& contents);

// ParaView collection (.pvd) of (time, file name) frames.
std::string PvdCollection(const std::vector<std::pair<double, std::string>>& frames);

// Particle and wall snapshots every `interval` seconds of simulated time into one
// directory (particles_NNNN.vtu, walls_NNNN.vtu), and their particles.pvd and walls.pvd.
class VtkSeries {
 public:
  // An empty directory writes nothing.
  VtkSeries(std::string directory, double interval, VtkFormat format = VtkFormat::kAscii);
  bool enabled() const { return !directory_.empty(); }
  // Whether the simulation has reached the next frame time.
  bool Due(const Simulation& sim) const { return enabled() && sim.time() >= next_; }
  // Writes a frame now. A frame at the time of the last one replaces it (a scenario's
  // closing frame after its last regular one).
  absl::Status Write(const Simulation& sim, const ParticleFrameExtras& extras = {});
  // Writes a frame when it is due (or `force`).
  absl::Status Maybe(const Simulation& sim, bool force = false,
                     const ParticleFrameExtras& extras = {});
  // Writes the two .pvd files; returns every file path written as a collection.
  absl::StatusOr<std::vector<std::string>> Finish();

 private:
  std::string directory_;
  double interval_ = 0.0, next_ = 0.0;
  VtkFormat format_ = VtkFormat::kAscii;
  int frame_ = 0;
  std::vector<std::pair<double, std::string>> particle_frames_, wall_frames_;
};

}  // namespace dem
