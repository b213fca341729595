// The cutter's ParaView frames against its tallies (docs/cutter.md, "ParaView output").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "dem/io/particle_output.h"
#include "dem/scenarios/cutter.h"
#include "tests/dem/vtu_reader.h"

namespace dem::scenario {
namespace {

namespace fs = std::filesystem;
using vtu::ReadVtu;
using vtu::VtuFile;

// The cheapest run that still fills every fate: the two coarsest kinds of particle,
// doubled in size (as the presets scale them) in a stream four of them wide.
CutterParams FramedRun(const std::string& name, VtkFormat format) {
  CutterParams p;
  p.scale = Scale::kSmoke;
  p.ore.groups = {{15.0, 0.40, 1.98}, {10.0, 0.60, 2.77}};
  p.particle_scale = 2.0;
  p.simulated_width_m = 0.12;
  p.drain_time_s = 0.3;
  p.threads = 1;
  const fs::path dir = fs::path(::testing::TempDir()) / ("crosscut_cutter_vtk_" + name);
  fs::remove_all(dir);
  p.vtk_directory = dir.string();
  p.vtk_interval_s = 0.05;
  p.vtk_format = format;
  return p;
}

std::vector<std::string> Frames(const CutterParams& p, const char* series) {
  std::vector<std::string> files = vtu::PvdFiles(p.vtk_directory + "/" + series);
  for (std::string& f : files) f = p.vtk_directory + "/" + f;
  return files;
}

int64_t Count(const VtuFile& f, const char* array, double value) {
  const std::vector<double>& v = f.at(array).values;
  return std::count(v.begin(), v.end(), value);
}

TEST(CutterVtk, TheLastFrameShowsEveryParticleWithTheFateItWasTallied) {
  CutterParams p = FramedRun("ascii", VtkFormat::kAscii);
  // Too shallow to drain, well below the wall's friction angle (26.6 degrees), so that some
  // of the sample is surely at rest, held, at the end: at 25 degrees it was still creeping at
  // about the 5 cm/s that counts as held, and the count hung on round-off.
  p.cutter_angle_deg = 20.0;
  absl::StatusOr<CutterResult> r = RunCutter(p, {});
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE(r->mass_balance_ok) << r->mass_balance_note;
  const std::vector<std::string> frames = Frames(p, "particles.pvd");
  ASSERT_GE(frames.size(), 3u);

  // Every frame: every array, one value per point, fates among the documented ones.
  for (const std::string& path : frames) {
    const VtuFile f = ReadVtu(path);
    const bool is_last = path == frames.back();
    for (const char* name : {"id", "size_group", "material", "radius", "diameter",
                             "ore_diameter_mm", "velocity", "speed", "angular_velocity",
                             "contact_force_sum_N", "fate", "in_lot", "retired", "position"}) {
      ASSERT_TRUE(f.has(name)) << path << ": " << name;
      ASSERT_EQ(f.at(name).tuples(), f.points) << path << ": " << name;
    }
    for (double fate : f.at("fate").values) {
      ASSERT_TRUE(fate >= 0 && fate < kParticleFateCount && fate == std::floor(fate)) << fate;
    }
    if (!is_last) {
      EXPECT_EQ(Count(f, "fate", static_cast<int>(ParticleFate::kHeld)), 0)
          << path << ": held is only known at the end";
    }
  }

  // The last frame: every particle fed, each with the fate it was tallied with.
  const VtuFile last = ReadVtu(frames.back());
  int64_t lot = 0, sample = 0, held = 0, reject = 0, left = 0, in_flight = 0;
  for (const GroupTally& g : r->groups) {
    lot += g.lot_count;
    sample += g.sample_count;
    held += g.sample_held_count;
    reject += g.reject_count;
    left += g.left_count;
    in_flight += g.in_flight_count;
  }
  ASSERT_GT(held, 0);
  ASSERT_GT(sample, held);
  ASSERT_GT(reject, 0);
  EXPECT_EQ(static_cast<int64_t>(last.points), r->particles_inserted);
  const auto fates = [&](ParticleFate f) { return Count(last, "fate", static_cast<int>(f)); };
  EXPECT_EQ(fates(ParticleFate::kSample) + fates(ParticleFate::kHeld), sample);
  EXPECT_EQ(fates(ParticleFate::kHeld), held);
  EXPECT_EQ(fates(ParticleFate::kReject), reject);
  EXPECT_EQ(fates(ParticleFate::kLeft), left);
  EXPECT_EQ(fates(ParticleFate::kInFlight) + fates(ParticleFate::kLot), in_flight);
  EXPECT_EQ(Count(last, "in_lot", 1), lot);
  // Most of the run has left the simulation by the end; the frame still shows it.
  EXPECT_GT(Count(last, "retired", 1), sample / 2);
  std::vector<std::string> fate_names;
  for (int f = 0; f < kParticleFateCount; ++f)
    fate_names.push_back(ParticleFateName(static_cast<ParticleFate>(f)));
  EXPECT_EQ(last.at("fate_names").strings, fate_names);

  // Group 0 is the ore's first (its coarsest), simulated at twice its size.
  for (size_t k = 0; k < last.points; ++k) {
    const int g = static_cast<int>(last.at("size_group").values[k]);
    ASSERT_TRUE(g == 0 || g == 1) << g;
    EXPECT_EQ(last.at("ore_diameter_mm").values[k], p.ore.groups[g].diameter_mm);
    EXPECT_NEAR(last.at("diameter").values[k], 2.0 * p.ore.groups[g].diameter_mm * 1e-3, 1e-15);
  }

  // The walls by the scenario's names, the cutter by its pieces.
  const VtuFile walls = ReadVtu(Frames(p, "walls.pvd").back());
  EXPECT_EQ(walls.at("wall_names").strings,
            (std::vector<std::string>{"belt", "skirt_left", "skirt_right", "flap", "cutter"}));
  const std::vector<std::string>& parts = walls.at("part_names").strings;
  for (const char* piece :
       {"cutter.leading_lip", "cutter.trailing_lip", "cutter.bottom", "cutter.receptacle_floor"}) {
    EXPECT_NE(std::find(parts.begin(), parts.end(), piece), parts.end()) << piece;
  }
  for (double part : walls.at("part").values) ASSERT_LT(part, parts.size());
  EXPECT_EQ(walls.at("wall").tuples(), walls.cells);
}

TEST(CutterVtk, BinaryFramesHoldTheAsciiFramesNumbersAndWritingNoneChangesNoTally) {
  const CutterParams ascii = FramedRun("a", VtkFormat::kAscii);
  const CutterParams binary = FramedRun("b", VtkFormat::kBinary);
  CutterParams none = ascii;
  none.vtk_directory.clear();
  absl::StatusOr<CutterResult> a = RunCutter(ascii, {}), b = RunCutter(binary, {}),
                               c = RunCutter(none, {});
  ASSERT_TRUE(a.ok() && b.ok() && c.ok()) << a.status() << b.status() << c.status();
  for (const CutterResult* other : {&*b, &*c}) {
    EXPECT_EQ(a->steps, other->steps);
    ASSERT_EQ(a->groups.size(), other->groups.size());
    for (size_t g = 0; g < a->groups.size(); ++g) {
      EXPECT_EQ(a->groups[g].lot_count, other->groups[g].lot_count);
      EXPECT_EQ(a->groups[g].sample_count, other->groups[g].sample_count);
      EXPECT_EQ(a->groups[g].reject_count, other->groups[g].reject_count);
      EXPECT_EQ(a->groups[g].sample_held_count, other->groups[g].sample_held_count);
    }
    EXPECT_EQ(a->sample_mass_kg, other->sample_mass_kg);
  }
  for (const char* series : {"particles.pvd", "walls.pvd"}) {
    const std::vector<std::string> fa = Frames(ascii, series), fb = Frames(binary, series);
    ASSERT_EQ(fa.size(), fb.size());
    for (size_t k = 0; k < fa.size(); ++k) {
      const VtuFile x = ReadVtu(fa[k]), y = ReadVtu(fb[k]);
      EXPECT_EQ(y.header_type, "UInt64");
      ASSERT_EQ(x.arrays.size(), y.arrays.size()) << fa[k];
      for (const auto& [name, array] : x.arrays) {
        ASSERT_TRUE(y.has(name)) << fb[k] << ": " << name;
        EXPECT_EQ(y.at(name).format, "binary");
        ASSERT_EQ(array.values, y.at(name).values) << fb[k] << ": " << name;
        ASSERT_EQ(array.strings, y.at(name).strings) << fb[k] << ": " << name;
      }
    }
  }
}

}  // namespace
}  // namespace dem::scenario
