#pragma once
// Particle and wall state files. Every writer writes a temporary file next to the
// target and renames it into place, so a reader never sees a half-written file.
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"

#include "absl/status/status.h"
#include "dem/simulation.h"

namespace dem {

// CSV, one row per particle sorted by persistent id:
// id,size_group,material,radius_m,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s
// Numbers are printed in their shortest round-trip form, so equal states give equal files.
absl::Status WriteParticlesCsv(const Simulation& sim, const std::string& path);

// ASCII VTK XML UnstructuredGrid (.vtu) of VTK_VERTEX cells, one per particle (sorted
// by id), with point data id, size_group (the default colouring), material, radius,
// diameter, velocity (vector) and speed. In ParaView, show it with the "Point Gaussian"
// representation scaled by radius to see spheres.
absl::Status WriteParticlesVtu(const Simulation& sim, const std::string& path);

// ASCII .vtu of every mesh wall's triangles at the current time (VTK_TRIANGLE), cell
// data `wall` = index of the wall in the scene. Infinite planes are not drawn.
absl::Status WriteWallsVtu(const Simulation& sim, const std::string& path);

// Writes `contents` to `path` through a temporary file and a rename.
absl::Status WriteFileAtomically(const std::string& path, const std::string& contents);

// ParaView collection (.pvd) of (time, file name) frames.
std::string PvdCollection(const std::vector<std::pair<double, std::string>>& frames);

// Particle and wall snapshots every `interval` seconds of simulated time into one
// directory (particles_NNNN.vtu, walls_NNNN.vtu), and their particles.pvd and walls.pvd.
class VtkSeries {
 public:
  VtkSeries(std::string directory, double interval);  // empty directory = writes nothing
  bool enabled() const { return !directory_.empty(); }
  // Writes a frame when the simulation has reached the next frame time (or `force`).
  absl::Status Maybe(const Simulation& sim, bool force = false);
  // Writes the two .pvd files; returns every file path written as a collection.
  absl::StatusOr<std::vector<std::string>> Finish();

 private:
  std::string directory_;
  double interval_ = 0.0, next_ = 0.0;
  int frame_ = 0;
  std::vector<std::pair<double, std::string>> particle_frames_, wall_frames_;
};

}  // namespace dem
