#pragma once
// Scene files: a hand-written YAML description of one DEM run (materials, contact
// model, walls, particle groups, duration, outputs), parsed into a SimulationConfig
// and initial particles, and run with RunScene. The format is documented key by key
// in docs/scene-format.md; every error names the file, the key path, the value and
// what is allowed, e.g.
//   scene.yaml: walls[2].motion.speed=-3 must be in [0, 100] m/s (line 14)
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/io/vtk_format.h"
#include "dem/particles.h"
#include "dem/simulation.h"

namespace dem {

struct OutputSpec {
  std::string directory;           // relative paths are relative to the working directory
  std::vector<double> state_times; // s: particle CSV + VTU (and mesh walls VTU) at these times
  VtkFormat vtk_format = VtkFormat::kAscii;  // of those VTU files
  double energy_interval = 0.0;    // s; 0 = none: energies.csv rows
                                   // (time, translational, rotational, potential, elastic, total J)
  double contact_interval = 0.0;   // s; 0 = none: contacts.csv rows
                                   // (time, particle_particle, particle_wall)
};

struct Scene {
  std::string name;
  SimulationConfig config;
  std::vector<ParticleInit> particles;
  double duration = 0.0;  // s
  OutputSpec output;
};

// Parses scene text. `source_name` prefixes every error message; `base_dir` is where
// relative file names in the scene (STL walls) are looked up.
absl::StatusOr<Scene> ParseScene(const std::string& yaml_text, const std::string& source_name,
                                 const std::string& base_dir);
// Reads and parses a scene file; relative names in it are relative to its directory.
absl::StatusOr<Scene> LoadSceneFile(const std::string& path);

struct SceneSummary {
  int64_t steps = 0;
  double simulated_time = 0.0;  // s
  double wall_seconds = 0.0;    // s, elapsed real time of the run
  double time_step = 0.0;       // s
  int64_t particles = 0;        // left at the end (domain removals excluded)
  int64_t neighbour_builds = 0;
  EnergyReport final_energy;
  ContactCounts final_contacts;
  std::vector<std::string> files_written;
};

// Creates the simulation, runs it to scene.duration stopping exactly (to whole steps)
// at every requested output time, and writes the outputs into scene.output.directory
// (created if missing). `progress` (may be empty) receives the completed fraction in
// [0, 1]. The scene itself is left unchanged.
absl::StatusOr<SceneSummary> RunScene(Scene& scene,
                                      const std::function<void(double fraction)>& progress);

}  // namespace dem
