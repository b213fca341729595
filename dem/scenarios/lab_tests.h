#pragma once
// The three laboratory tests the paper calibrated its particle-particle parameters with
// (section 3, Table 3): the lifting cylinder (repose angle), the shear box (its slope as
// the internal friction angle) and the draw-down test (the slopes left in its upper box
// and the heap in its lower box). Each fills its apparatus, lets the fill settle, acts
// (lifts the cylinder, opens the flap, drops the trapdoor), settles until static and
// measures its angles as PHYSICS.md says, with the fit quality, the spread over sectors
// or slices, and whether the material flowed at all.
// Geometry, presets and assumptions: docs/lab-tests.md.
#include <functional>
#include <stop_token>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/io/vtk_format.h"
#include "dem/measure/angle_measurement.h"
#include "dem/scenarios/common.h"

namespace dem::scenario {

enum class LabTest { kLiftingCylinder, kShearBox, kDrawDown };
const char* LabTestName(LabTest test);  // lifting_cylinder, shear_box, draw_down
absl::StatusOr<LabTest> ParseLabTest(const std::string& name);
// The angles a test measures, in the order its result lists them: repose_angle for the
// cylinder, internal_friction_angle for the shear box, both for the draw-down.
std::vector<std::string> LabTestAngleNames(LabTest test);

struct LabTestParams {
  LabTest test = LabTest::kLiftingCylinder;

  // Apparatus (paper section 3), inner dimensions.
  double cylinder_diameter_m = 0.100;
  double cylinder_height_m = 0.300;
  double lift_speed_m_s = 0.200;
  double shear_box_length_m = 0.400;  // along the slope; the flap is the wall at its end
  double shear_box_width_m = 0.300;
  double shear_box_height_m = 0.400;
  double upper_box_length_m = 0.400;  // draw-down upper box; the slopes run along its length
  double upper_box_width_m = 0.300;
  double upper_box_height_m = 0.100;
  double opening_fraction = 0.2;  // the bottom opening, a slot across the width, / length
  double lower_box_length_m = 0.450;
  double lower_box_width_m = 0.350;
  double lower_box_height_m = 0.150;
  // How the apparatus acts (assumptions, docs/lab-tests.md).
  double flap_speed_m_s = 1.0;      // the shear box's flap is lifted clear at this speed
  double trapdoor_speed_m_s = 3.0;  // the draw-down trapdoor drops away at this speed
  double fill_fraction = 0.0;  // of the apparatus height that is filled, [0.05, 1]; 0 = the
                               // preset's (smoke lifting cylinder 0.5, otherwise 1)

  // Settling: static when 99 % of the particles in the apparatus are below static_speed
  // for static_hold (PHYSICS.md asks it of the fastest; docs/lab-tests.md says why not);
  // a settle that has not got there after max_settle ends the run, flagged.
  double static_speed_m_s = 1e-3;
  double static_hold_s = 0.0;  // 0 = the preset's (smoke 0.1 s, otherwise 0.5 s)
  double max_settle_s = 0.0;   // 0 = the preset's (cylinder: smoke 0.6 s, otherwise 2 s;
                               // boxes: smoke 2.5 s, otherwise 3 s)

  // Scale presets: `finest_diameter_mm` coarsens every finer size group to it, keeping
  // its mass share (and divides the attractive force by the coarsening of the finest
  // group, which keeps the bulk cohesive stress); `simulated_width_m` narrows the boxes
  // (not the cylinder) between their side walls. 0 = the preset's. Smoke also softens
  // the particles to E = 1e6 Pa. Each run lists what its preset changed (docs/lab-tests.md).
  Scale scale = Scale::kStandard;
  double finest_diameter_mm = 0.0;
  double simulated_width_m = 0.0;

  OreModel ore{.steps_per_stage = kStreamStepsPerStage};
  uint64_t seed = 1;
  int threads = 0;  // 0 = all cores
  std::stop_token stop;  // as ScenarioRun::stop
  int64_t max_particles = 0;  // most particles alive at once; 0 = no cap
  std::string vtk_directory;
  double vtk_interval_s = 0.05;
  VtkFormat vtk_format = VtkFormat::kAscii;
};

// One measured angle and how it was measured.
struct AngleReport {
  std::string name;         // repose_angle, internal_friction_angle
  std::string where;        // what surface: "heap on the base plate", "upper box slopes", ...
  AngleMeasurement result;  // mean, spread, per-sector / per-slice fits
};

struct LabTestResult {
  LabTest test = LabTest::kLiftingCylinder;
  std::vector<AngleReport> angles;
  // Flowed: at least 5 % of the fill left its place (out of the cylinder's footprint, out
  // of the shear box, through the draw-down opening). A fill that did not flow has no
  // angle of repose to measure: the paper's Solution 1 blocked the draw-down test.
  bool flowed = false;
  double fill_mass_kg = 0.0, moved_mass_kg = 0.0;
  int64_t fill_count = 0;
  double bulk_density_kg_m3 = 0.0;  // of the settled fill
  bool static_reached = false;      // the final settle ended static, not at max_settle
  double settle_time_s = 0.0;       // from the end of the action to static
  double max_speed_m_s = 0.0;       // fastest particle in the apparatus at the end
  double p99_speed_m_s = 0.0;       // the speed 99 % of them do not exceed
  std::vector<std::string> preset_changes;
  int64_t particles = 0, steps = 0;
  double time_step_s = 0.0, simulated_time_s = 0.0, wall_seconds = 0.0;
  std::string model_spec;
  std::vector<std::string> files_written;
};

absl::Status ValidateLabTest(const LabTestParams& params);
absl::StatusOr<LabTestResult> RunLabTest(const LabTestParams& params,
                                         const std::function<void(double)>& progress);

}  // namespace dem::scenario
