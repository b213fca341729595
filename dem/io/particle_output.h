#pragma once
// Particle and wall state files. Every writer writes a temporary file next to the
// target and renames it into place, so a reader never sees a half-written file.
#include <string>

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

}  // namespace dem
