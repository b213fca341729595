#pragma once
// Reader for the LIGGGHTS `read_data` files of the benchmark problem
// (atom_style granular: "id type diameter density x y z" after the "Atoms" line).
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/particles.h"

namespace dem {

struct LiggghtsData {
  std::vector<ParticleInit> particles;  // in file order (id 1..N), size_group = type - 1
  std::vector<double> densities;        // per particle, kg/m^3
  Vec3 box_min = Vec3::Zero(), box_max = Vec3::Zero();
};

absl::StatusOr<LiggghtsData> ReadLiggghtsData(const std::string& path);

// SHA-256 of a file as 64 lowercase hex digits.
absl::StatusOr<std::string> FileSha256(const std::string& path);

}  // namespace dem
