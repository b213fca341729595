#include "dem/scenarios/cutter_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "absl/strings/str_format.h"
#include "dem/io/particle_output.h"
#include "dem/scenarios/cutter_feed.h"
#include "dem/scenarios/cutter_geometry.h"
#include "dem/scenarios/cutter_mouth.h"
#include "dem/scenarios/cutter_stroke.h"
#include "dem/scenarios/cutter_tally.h"
#include "dem/simulation.h"
#include "fmt/format.h"
#include "spdlog/spdlog.h"

namespace dem::scenario {
namespace {

// Where a particle ended up; every inserted particle has exactly one of these at the end.
enum class Fate : uint8_t { kActive, kSample, kReject, kLeft };

// Keeps the first `n` strokes, what was counted in later ones (a stray event past the last)
// added to the last kept.
void FoldStrokesFrom(std::vector<std::vector<StrokeCounts>>& strokes, size_t n, size_t groups) {
  if (n == 0) return;
  if (strokes.size() < n) strokes.resize(n, std::vector<StrokeCounts>(groups));
  for (size_t k = n; k < strokes.size(); ++k) {
    for (size_t g = 0; g < groups; ++g) {
      StrokeCounts& into = strokes[n - 1][g];
      into.lot += strokes[k][g].lot;
      into.sample += strokes[k][g].sample;
      into.mouth += strokes[k][g].mouth;
    }
  }
  strokes.resize(n);
}

// The lot and sample split by stroke must add up to the run's (the mouth's counts are the
// sum of its strokes by construction): each group whose strokes do not, named; empty when
// all do.
std::string StrokesThatDoNotAddUp(const std::vector<std::vector<StrokeCounts>>& strokes,
                                  const std::vector<GroupCounts>& groups) {
  std::string note;
  for (size_t g = 0; g < groups.size(); ++g) {
    int64_t lot = 0, sample = 0;
    for (const std::vector<StrokeCounts>& stroke : strokes) {
      lot += stroke[g].lot;
      sample += stroke[g].sample;
    }
    if (lot != groups[g].lot || sample != groups[g].sample) {
      note += fmt::format(
          "group {} ({} mm): the strokes' lot and sample add up to {} and {}, the run's are {} "
          "and {}; ",
          g + 1, groups[g].ore_diameter_mm, lot, sample, groups[g].lot, groups[g].sample);
    }
  }
  return note;
}

double Quantile(std::vector<std::pair<double, double>> value_weight, double q) {
  std::sort(value_weight.begin(), value_weight.end());
  double total = 0.0;
  for (const auto& [v, w] : value_weight) total += w;
  double acc = 0.0;
  for (const auto& [v, w] : value_weight) {
    acc += w;
    if (acc >= q * total) return v;
  }
  return value_weight.empty() ? 0.0 : value_weight.back().first;
}

// What the preset changed of the plant stream and what it kept; `p` as simulated.
std::vector<std::string> DescribePreset(const CutterParams& p, const CutterPreset& preset,
                                        double d_min, double d_max) {
  std::vector<std::string> changes;
  const double width = preset.simulated_width_m;
  const double flux = p.feed_t_h / 3.6 / p.stream_width_m;  // kg/s per m of stream width
  const double feed = preset.simulated_feed_kg_s;
  if (preset.particle_scale != 1.0) {
    changes.push_back(fmt::format(
        "particle diameters and aperture x {:g}: {:g} to {:g} mm particles, aperture {:g} mm",
        preset.particle_scale, d_min * 1e3, d_max * 1e3, p.aperture_mm));
  }
  if (width < p.stream_width_m) {
    changes.push_back(fmt::format(
        "stream width {:.3f} m -> {:.3f} m simulated ({:.1f} largest diameters), feed {:.1f} -> "
        "{:.2f} t/h: mass flux per unit width kept at {:.2f} kg/s per m",
        p.stream_width_m, width, width / d_max, p.feed_t_h, feed * 3.6, flux));
  }
  changes.push_back(fmt::format(
      "kept: aperture / largest diameter {:.2f}, cutter speed {:.2f} m/s, size distribution by "
      "mass, belt speed {:.2f} m/s, drop height {:.2f} m",
      p.aperture_mm * 1e-3 / d_max, p.velocity_cm_s / 100.0, p.belt_speed_m_s, p.drop_height_m));
  return changes;
}

// The stream as it crosses the lip plane in a short window soon after its first arrival:
// where it falls and how fast, for planning the strokes.
struct Pilot {
  double first_arrival = -1.0, start = -1.0, end = -1.0;
  std::vector<std::pair<double, double>> x_mass;
  double vz_mass_sum = 0.0, mass = 0.0;
};

class CutterRun {
 public:
  CutterRun(const CutterParams& params, const std::function<void(double)>& progress,
            double park_offset_m, double* park_shortfall_m);
  absl::StatusOr<CutterResult> Run();

 private:
  absl::Status SetUp();
  absl::Status CreateSimulation();
  void Register(const ParticleInit& init);
  absl::Status Loop();
  double TrackParticles(double t, double xc, std::vector<uint32_t>& absorb);
  void FirstCrossing(uint32_t id, size_t k, double t);
  void WeighWhatRidesOnTheLips(double xc);
  void MeasureFillAtStrokeEnd(double t, double xc);
  void RemoveParticles(const std::vector<uint32_t>& absorb);
  absl::Status PlanStrokesAfterThePilot(double t);
  absl::Status ApplyStoppingRule(double t, double xc);
  absl::Status EndAfterStroke(int strokes);
  StrokeCounts& Stroke(int stroke, uint8_t group);
  int SampleStroke(uint32_t id, double t) const;
  std::vector<std::vector<StrokeCounts>> StrokesWithMouth() const;
  std::vector<std::vector<StrokeCounts>> ProvisionalStrokes(int done, double t, double xc) const;
  void DescribeTheStop(const std::vector<std::vector<StrokeCounts>>& strokes);
  absl::Status Feed(double t);
  void AccountForTheRemaining();
  void Tally();
  ParticleTally TallyOf(uint32_t id) const;
  absl::Status WriteFrame();

  const CutterParams& params_;
  const std::function<void(double)>& progress_;
  const double park_offset_m_;
  double* park_shortfall_m_;
  std::chrono::steady_clock::time_point wall_start_;
  CutterParams p_;  // as simulated: diameters and aperture scaled, drain time resolved
  CutterPreset preset_;
  double d_max_ = 0.0, d_min_ = 1e9;
  CutterResult result_;

  CutterPlant plant_;
  CutterShape shape_;
  CutterDrive drive_;
  CutterTrack track_{0.0};
  SimulationConfig config_;
  size_t cutter_wall_ = 0;
  std::optional<CutterFeed> feed_;
  std::unique_ptr<Simulation> sim_;
  std::optional<CutterMouth> mouth_;
  std::optional<VtkSeries> vtk_;

  // By persistent id: fate, whether it crossed the lip plane and was counted in the lot,
  // its height at the last check, and (set by the final account) whether it was held.
  std::vector<Fate> fate_;
  std::vector<uint8_t> crossed_, in_lot_, held_at_end_;
  std::vector<float> last_z_;
  std::vector<GroupCounts> counts_;
  std::vector<std::vector<StrokeCounts>> strokes_;  // [stroke][group]: lot and sample

  // Timeline: feed; first arrivals at the lip plane; the pilot; the strokes; the feed
  // stops so that the stream stays steady to the end of the cut; drain.
  int check_every_ = 1;
  double next_batch_ = 0.0, feed_stop_ = 1e300, run_end_ = 1e300, estimated_end_ = 0.0;
  Pilot pilot_;
  size_t windows_closed_ = 0;  // strokes whose fill has been checked
  int next_rule_check_ = 0;    // strokes done at the stopping rule's next check
  bool stopped_by_rule_ = false;
  int64_t peak_particles_ = 0;
  double fill_top_at_cut_end_ = -std::numeric_limits<double>::infinity();
  double peak_riding_ = 0.0, riding_sum_ = 0.0;  // kg on the lips or over the slot, in the cut
  int64_t riding_samples_ = 0;
  double held_body_ = 0.0, held_lips_ = 0.0, draining_ = 0.0;  // kg, at the end
  int64_t active_ids_ = 0, active_in_store_ = 0;  // never removed; of those, still simulated

  // The ParaView frames (docs/cutter.md): each particle's fate as tallied so far, and the
  // particles taken out of the simulation, drawn where they left it, the sample riding on
  // in the receptacle. Bookkeeping for the output only: the simulation never sees it.
  std::vector<RetiredParticle> retired_;
  std::vector<double> retired_cutter_x_;  // where the cutter was when each was taken out
  std::vector<double> ore_diameter_mm_;   // the user's sizes, before particle_scale
};

CutterRun::CutterRun(const CutterParams& params, const std::function<void(double)>& progress,
                     double park_offset_m, double* park_shortfall_m)
    : params_(params),
      progress_(progress),
      park_offset_m_(park_offset_m),
      park_shortfall_m_(park_shortfall_m) {}

absl::StatusOr<CutterResult> CutterRun::Run() {
  if (absl::Status s = SetUp(); !s.ok()) return s;
  if (absl::Status s = CreateSimulation(); !s.ok()) return s;
  if (absl::Status s = Loop(); !s.ok()) return s;
  AccountForTheRemaining();
  Tally();
  // The closing frame: every particle with its final fate.
  if (vtk_->enabled()) {
    if (absl::Status s = WriteFrame(); !s.ok()) return s;
  }
  absl::StatusOr<std::vector<std::string>> pvd_files = vtk_->Finish();
  if (!pvd_files.ok()) return pvd_files.status();
  result_.files_written = std::move(*pvd_files);
  if (progress_) progress_(1.0);
  return std::move(result_);
}

absl::Status CutterRun::SetUp() {
  preset_ = ResolveCutterPreset(params_);
  p_ = params_;
  for (SizeGroup& g : p_.ore.groups) g.diameter_mm *= preset_.particle_scale;
  p_.aperture_mm *= preset_.particle_scale;
  if (p_.drain_time_s == 0.0) p_.drain_time_s = p_.scale == Scale::kSmoke ? 0.3 : 1.0;
  wall_start_ = std::chrono::steady_clock::now();
  absl::StatusOr<BoundModel> bound = BindOreModel(p_.ore);
  if (!bound.ok()) return bound.status();
  for (const SizeGroup& g : p_.ore.groups) {
    d_max_ = std::max(d_max_, g.diameter_mm * 1e-3);
    d_min_ = std::min(d_min_, g.diameter_mm * 1e-3);
  }
  result_.model_spec = bound->model.ToString();
  result_.simulated_width_m = preset_.simulated_width_m;
  result_.simulated_feed_kg_s = preset_.simulated_feed_kg_s;
  result_.preset_changes = DescribePreset(p_, preset_, d_min_, d_max_);

  absl::StatusOr<CutterPlant> plant =
      LayOutPlant(p_, preset_.simulated_width_m, preset_.simulated_feed_kg_s, d_max_);
  if (!plant.ok()) return plant.status();
  plant_ = *plant;
  absl::StatusOr<CutterShape> shape = ShapeCutter(p_, plant_.half_width, d_max_);
  if (!shape.ok()) return shape.status();
  shape_ = *shape;
  drive_ = MakeCutterDrive(p_.velocity_cm_s, p_.acceleration_m_s2);
  track_ = CutterTrack(
      CutterParkX(plant_.flap_bottom.x(), d_max_, shape_.reach(), drive_, park_offset_m_));

  config_ = ConfigFromModel(*bound, p_.threads, p_.max_particles);
  config_.track_contact_forces = !p_.vtk_directory.empty();  // for the frames only
  CutterScene scene = BuildCutterScene(plant_, shape_, p_.belt_speed_m_s, track_.x_park());
  config_.walls = std::move(scene.walls);
  config_.domain = scene.domain;
  cutter_wall_ = scene.cutter_wall;
  return absl::OkStatus();
}

void CutterRun::Register(const ParticleInit& init) {
  ++counts_[init.size_group].inserted;
  fate_.push_back(Fate::kActive);
  crossed_.push_back(0);
  in_lot_.push_back(0);
  last_z_.push_back(static_cast<float>(init.position.z()));
  mouth_->Add();
}

// The simulation is created with the first batch: it needs particles to bind the model
// (adhesive distance) and to choose the time step.
absl::Status CutterRun::CreateSimulation() {
  feed_.emplace(p_, plant_, preset_.simulated_feed_kg_s, d_max_);
  counts_.resize(p_.ore.groups.size());
  for (size_t g = 0; g < counts_.size(); ++g) {
    counts_[g].ore_diameter_mm = params_.ore.groups[g].diameter_mm;
    counts_[g].simulated_diameter_mm = p_.ore.groups[g].diameter_mm;
    counts_[g].particle_mass_kg = feed_->particle_mass(g);
    counts_[g].grade_g_t = p_.ore.groups[g].grade_g_t;
  }
  mouth_.emplace(shape_, d_max_, counts_.size());
  CutterFeed::Batch first = feed_->Next({});
  if (first.unplaced > 0) {
    return absl::InternalError(absl::StrFormat(
        "feed: %d particles of the first batch found no place in the %g m bed on the belt",
        first.unplaced, plant_.batch_height));
  }
  for (const ParticleInit& init : first.particles) Register(init);
  absl::StatusOr<std::unique_ptr<Simulation>> created =
      Simulation::Create(std::move(config_), first.particles);
  if (!created.ok()) return created.status();
  sim_ = std::move(*created);
  const double dt = sim_->time_step().time_step;
  result_.time_step_s = dt;

  check_every_ = std::max(1, static_cast<int>(std::lround(1e-4 / dt)));
  next_batch_ = plant_.batch_dt;
  vtk_.emplace(p_.vtk_directory, p_.vtk_interval_s, p_.vtk_format);
  for (const SizeGroup& g : params_.ore.groups) ore_diameter_mm_.push_back(g.diameter_mm);
  const double reach = shape_.reach(), speed = drive_.speed;
  estimated_end_ = 1.2 +
                   PlannedStrokes(p_) *
                       ((2.0 * reach + 0.15) / speed + 2.0 * speed / p_.acceleration_m_s2) +
                   p_.drain_time_s * 0.3;
  return absl::OkStatus();
}

absl::Status CutterRun::Loop() {
  for (;;) {
    if (absl::Status s = sim_->Run(check_every_); !s.ok()) return s;
    const double t = sim_->time();
    const double xc = track_.X(t);
    peak_particles_ = std::max<int64_t>(peak_particles_, sim_->particles().size());
    std::vector<uint32_t> absorb;
    const double max_speed_sq = TrackParticles(t, xc, absorb);
    if (track_.InWindow(t)) WeighWhatRidesOnTheLips(xc);
    MeasureFillAtStrokeEnd(t, xc);
    RemoveParticles(absorb);
    if (vtk_->Due(*sim_)) {
      if (absl::Status s = WriteFrame(); !s.ok()) return s;
    }
    if (absl::Status s = PlanStrokesAfterThePilot(t); !s.ok()) return s;
    if (absl::Status s = ApplyStoppingRule(t, xc); !s.ok()) return s;
    if (absl::Status s = Feed(t); !s.ok()) return s;

    if (progress_) progress_(std::min(0.99, t / estimated_end_));
    if (params_.stop.stop_requested()) {
      return absl::CancelledError(absl::StrFormat("cutter: stopped at t=%g s (asked to stop)", t));
    }
    if (sim_->step_count() % (200 * check_every_) == 0) {
      spdlog::debug(
          "cutter: t = {:.4f} s, {} particles, {} neighbour builds, cutter at x = {:.3f} m", t,
          sim_->particles().size(), sim_->neighbour_builds(), xc);
    }
    // Drain: the cutter has stopped and nothing moves any more, or the wait is over.
    const bool strokes_done = track_.started() && t > track_.plan().stop_time;
    if (strokes_done && t > feed_stop_ + pilot_.first_arrival) {
      if (run_end_ == 1e300) run_end_ = t + p_.drain_time_s;
      if (max_speed_sq < 0.05 * 0.05 || t >= run_end_) break;
    }
    if (t > 120.0) return absl::InternalError("cutter run passed 120 s of simulated time");
  }
  return absl::OkStatus();
}

// Follows every active particle over the last check: the mouth's account, the lot, the
// pilot's sample, and what the cutter took (`absorb`: into the receptacle) or let fall
// past it. Returns the largest squared speed.
double CutterRun::TrackParticles(double t, double xc, std::vector<uint32_t>& absorb) {
  const ParticleStore& ps = sim_->particles();
  double max_speed_sq = 0.0;
  for (size_t k = 0; k < ps.size(); ++k) {
    const uint32_t id = ps.id[k];
    if (fate_[id] != Fate::kActive) continue;
    const Vec3& x = ps.position[k];
    const uint8_t g = ps.size_group[k];
    mouth_->Watch(id, g, last_z_[id], x, ps.velocity[k], ps.radius[k], t, track_);
    const bool down_through_lip_plane = last_z_[id] > 0.0f && x.z() <= 0.0;
    if (down_through_lip_plane && !crossed_[id]) FirstCrossing(id, k, t);
    if (down_through_lip_plane) mouth_->Pass(id, g, x, xc, t, track_);
    last_z_[id] = static_cast<float>(x.z());
    max_speed_sq = std::max(max_speed_sq, ps.velocity[k].squaredNorm());
    if (mouth_->delimited(id) && InCutterReceptacle(shape_, x, ps.radius[k], xc)) {
      fate_[id] = Fate::kSample;
      ++counts_[g].sample;
      ++Stroke(SampleStroke(id, t), g).sample;
      absorb.push_back(id);
      continue;
    }
    if (crossed_[id] && x.z() < -d_max_ && !InCutterBody(shape_, x, ps.radius[k], xc) &&
        FellPastTheLips(shape_, x, d_max_, xc)) {
      fate_[id] = Fate::kReject;
      ++counts_[g].reject;
      absorb.push_back(id);
    }
  }
  return max_speed_sq;
}

// The first time down through the lip plane, wherever: the stream's arrival, the lot
// during a window, the pilot's sample during its window.
void CutterRun::FirstCrossing(uint32_t id, size_t k, double t) {
  const ParticleStore& ps = sim_->particles();
  crossed_[id] = 1;
  if (pilot_.first_arrival < 0.0) pilot_.first_arrival = t;
  if (track_.InWindow(t)) {
    ++counts_[ps.size_group[k]].lot;
    ++Stroke(track_.StrokeAt(t), ps.size_group[k]).lot;
    in_lot_[id] = 1;
  }
  if (t >= pilot_.start && t < pilot_.end && pilot_.start >= 0.0) {
    pilot_.x_mass.push_back({ps.position[k].x(), ps.mass[k]});
    pilot_.vz_mass_sum += -ps.velocity[k].z() * ps.mass[k];
    pilot_.mass += ps.mass[k];
  }
}

// Material carried along on the lips or bridging the slot while the cutter is in the
// stream: what keeps the stream from falling into it.
void CutterRun::WeighWhatRidesOnTheLips(double xc) {
  const ParticleStore& ps = sim_->particles();
  const Vec3 cutter_velocity = sim_->walls()[cutter_wall_].linear_velocity;
  const double reach = shape_.reach();
  double riding = 0.0;
  for (size_t k = 0; k < ps.size(); ++k) {
    if (fate_[ps.id[k]] != Fate::kActive) continue;
    const Vec3& x = ps.position[k];
    if (std::abs(x.x() - xc) < reach + ps.radius[k] && std::abs(x.y()) < shape_.half_length &&
        x.z() > -shape_.lip_dz - ps.radius[k] && x.z() < 2.0 * d_max_ &&
        !InCutterBody(shape_, x, ps.radius[k], xc) &&
        (ps.velocity[k] - cutter_velocity).norm() < 0.1) {
      riding += ps.mass[k];
    }
  }
  peak_riding_ = std::max(peak_riding_, riding);
  riding_sum_ += riding;
  ++riding_samples_;
}

// The settled fill at the end of each stroke; overflow is judged on the highest.
void CutterRun::MeasureFillAtStrokeEnd(double t, double xc) {
  const std::vector<std::pair<double, double>>& windows = track_.plan().windows;
  if (windows_closed_ >= windows.size() || t < windows[windows_closed_].second) return;
  ++windows_closed_;
  const ParticleStore& ps = sim_->particles();
  for (size_t k = 0; k < ps.size(); ++k) {
    if (fate_[ps.id[k]] == Fate::kActive &&
        InCutterBody(shape_, ps.position[k], ps.radius[k], xc) && ps.velocity[k].norm() < 0.1) {
      fill_top_at_cut_end_ = std::max(fill_top_at_cut_end_, ps.position[k].z() + ps.radius[k]);
    }
  }
}

// Takes out what the cutter took or let past; what the simulation dropped on its own has
// left the domain elsewhere.
void CutterRun::RemoveParticles(const std::vector<uint32_t>& absorb) {
  sim_->RemoveParticles(absorb);
  for (const RemovedParticle& r : sim_->removed()) {
    if (fate_[r.id] == Fate::kActive) {
      fate_[r.id] = Fate::kLeft;
      ++counts_[r.size_group].left;
    }
    if (vtk_->enabled()) {
      retired_.push_back({r.id, r.size_group, r.material, r.radius, r.position, r.velocity,
                          r.angular_velocity, TallyOf(r.id)});
      retired_cutter_x_.push_back(track_.X(r.time));
    }
  }
  sim_->ClearRemoved();
}

// The pilot: once the stream has reached the lip plane and settled into its path, a short
// window locates it; at its end the strokes are planned and the cutter starts.
absl::Status CutterRun::PlanStrokesAfterThePilot(double t) {
  constexpr double kWindow = 0.05;  // s
  if (pilot_.first_arrival >= 0.0 && pilot_.start < 0.0) {
    pilot_.start = pilot_.first_arrival + 0.08;
    pilot_.end = pilot_.start + kWindow;
  }
  if (track_.started() || pilot_.end <= 0.0 || t < pilot_.end) return absl::OkStatus();
  // At smoke scale the feed arrives in pulses (a batch per insertion) and a window can fall
  // between two: it is widened, a pulse at a time, before the stream is called absent.
  constexpr double kWidest = 0.5;  // s
  if (pilot_.x_mass.size() < 10 && pilot_.end - pilot_.start < kWidest - 1e-9) {
    pilot_.end += kWindow;
    return absl::OkStatus();
  }
  if (pilot_.end - pilot_.start > kWindow + 1e-9) {
    result_.run_notes.push_back(absl::StrFormat(
        "pilot window widened to [%g, %g] s: the stream arrived in pulses", pilot_.start,
        pilot_.end));
  }
  if (pilot_.x_mass.size() < 10) {
    return absl::InternalError(absl::StrFormat(
        "pilot window [%g, %g] s: only %d particles crossed the lip plane; the stream did "
        "not establish",
        pilot_.start, pilot_.end, pilot_.x_mass.size()));
  }
  result_.stream_x_min_m = Quantile(pilot_.x_mass, 0.005);
  result_.stream_x_max_m = Quantile(pilot_.x_mass, 0.995);
  result_.stream_speed_m_s = pilot_.vz_mass_sum / pilot_.mass;
  StrokeSetting setting;
  setting.stream_x_min = result_.stream_x_min_m;
  setting.stream_x_max = result_.stream_x_max_m;
  setting.x_park = track_.x_park();
  setting.reach = shape_.reach();
  setting.half_aperture = shape_.half_aperture;
  setting.cuts = PlannedStrokes(p_);
  absl::StatusOr<StrokePlan> plan =
      PlanStrokes(t, setting, drive_, p_.flap_distance_m, park_shortfall_m_);
  if (!plan.ok()) return plan.status();
  if (absl::Status s = sim_->SetWallMotion(cutter_wall_, plan->motion); !s.ok()) return s;
  track_.Start(std::move(*plan));
  const double cut_start = track_.plan().windows.front().first;
  const double cut_end = track_.plan().windows.back().second;
  feed_stop_ = cut_end - pilot_.first_arrival + 0.1;
  result_.cut_start_s = cut_start;
  result_.cut_end_s = cut_end;
  next_rule_check_ = MinimumStrokes(p_);
  const int planned = PlannedStrokes(p_);
  spdlog::info(
      "cutter: stream at the lip plane x = {:.3f} .. {:.3f} m, {:.2f} m/s down; {} cut{} "
      "from t = {:.3f} s to {:.3f} s{}",
      result_.stream_x_min_m, result_.stream_x_max_m, result_.stream_speed_m_s, planned,
      planned == 1 ? "" : "s", cut_start, cut_end,
      StoppingRuleOn(p_) ? " at most (the stopping rule may end them sooner)" : "");
  return absl::OkStatus();
}

StrokeCounts& CutterRun::Stroke(int stroke, uint8_t group) {
  const size_t k = static_cast<size_t>(std::max(stroke, 0));
  if (k >= strokes_.size()) strokes_.resize(k + 1, std::vector<StrokeCounts>(counts_.size()));
  return strokes_[k][group];
}

// A sample particle's stroke: the one it headed into or passed in at the mouth, so that a
// stroke's capture is sample over ballistic of the same particles; else the stroke now.
int CutterRun::SampleStroke(uint32_t id, double t) const {
  const int stroke = mouth_->stroke(id);
  return stroke >= 0 ? stroke : track_.StrokeAt(t);
}

// Every stroke's lot and sample with its mouth counts.
std::vector<std::vector<StrokeCounts>> CutterRun::StrokesWithMouth() const {
  const size_t n =
      std::max({track_.plan().windows.size(), strokes_.size(), mouth_->strokes_counted()});
  std::vector<std::vector<StrokeCounts>> out(n, std::vector<StrokeCounts>(counts_.size()));
  for (size_t k = 0; k < n; ++k) {
    for (size_t g = 0; g < counts_.size(); ++g) {
      if (k < strokes_.size()) out[k][g] = strokes_[k][g];
      out[k][g].mouth = mouth_->stroke_counts(k, g);
    }
  }
  return out;
}

// The first `done` strokes as the final account would tally them if the run ended now:
// what is in the cutter body counts as sample.
std::vector<std::vector<StrokeCounts>> CutterRun::ProvisionalStrokes(int done, double t,
                                                                     double xc) const {
  std::vector<std::vector<StrokeCounts>> strokes = StrokesWithMouth();
  FoldStrokesFrom(strokes, static_cast<size_t>(done), counts_.size());
  const ParticleStore& ps = sim_->particles();
  for (size_t k = 0; k < ps.size(); ++k) {
    const uint32_t id = ps.id[k];
    if (fate_[id] == Fate::kActive && InCutterBody(shape_, ps.position[k], ps.radius[k], xc))
      ++strokes[std::min(SampleStroke(id, t), done - 1)][ps.size_group[k]].sample;
  }
  return strokes;
}

// The stopping rule: in the dwell after each stroke from the fewest allowed on, the
// provisional tally decides whether the next stroke is struck. The decision reads only what
// the run has counted so far, so it is the same whatever the thread count.
absl::Status CutterRun::ApplyStoppingRule(double t, double xc) {
  if (!StoppingRuleOn(p_) || !track_.started() || stopped_by_rule_) return absl::OkStatus();
  const int done = next_rule_check_;
  const int planned = static_cast<int>(track_.plan().windows.size());
  if (done >= planned || t < track_.plan().StrokeStop(done) + 0.5 * kReversalDwell)
    return absl::OkStatus();
  ++next_rule_check_;
  const StoppingVerdict v =
      CheckStoppingRule(counts_, StrokeStandardErrors(counts_, ProvisionalStrokes(done, t, xc)),
                        p_.until_fse_free_se_pct, p_.until_eq1_se_pct);
  const double size_mm = counts_[v.group].ore_diameter_mm;
  result_.stopping_checks.push_back({done, v.largest_se_pct, size_mm, v.estimator});
  spdlog::info("cutter: after {} strokes the largest SE is {:.2f} % ({}, the {:g} mm group){}",
               done, v.largest_se_pct, v.estimator, size_mm, v.met ? ": stopping" : "");
  if (!v.met) return absl::OkStatus();
  stopped_by_rule_ = true;
  return EndAfterStroke(done);
}

// Ends the strokes after `strokes` of them: the cutter stays where that stroke stopped, and
// the feed stops as it would have for a plan of that many.
absl::Status CutterRun::EndAfterStroke(int strokes) {
  if (absl::Status s = sim_->EndShuttleAfterPass(cutter_wall_, strokes); !s.ok()) return s;
  track_.EndAfterStroke(strokes);
  mouth_->FoldStrokesFrom(static_cast<size_t>(strokes));
  FoldStrokesFrom(strokes_, static_cast<size_t>(strokes), counts_.size());
  const double cut_end = track_.plan().windows.back().second;
  feed_stop_ = std::min(feed_stop_, cut_end - pilot_.first_arrival + 0.1);
  result_.cut_end_s = cut_end;
  estimated_end_ = track_.plan().stop_time + p_.drain_time_s * 0.3;
  return absl::OkStatus();
}

// Why the strokes ended, in words, with the final tally's largest SE.
void CutterRun::DescribeTheStop(const std::vector<std::vector<StrokeCounts>>& strokes) {
  const size_t cuts = strokes.size();
  if (!StoppingRuleOn(p_)) {
    result_.stop_reason = fmt::format("{} stroke{} asked for (cuts={})", cuts,
                                      cuts == 1 ? "" : "s", p_.cuts);
    return;
  }
  const StoppingVerdict v =
      CheckStoppingRule(counts_, StrokeStandardErrors(counts_, strokes), p_.until_fse_free_se_pct,
                        p_.until_eq1_se_pct);
  const double limit = v.estimator == "eq1" ? p_.until_eq1_se_pct : p_.until_fse_free_se_pct;
  const std::string worst =
      fmt::format("the largest SE is the {:g} mm group's {} SE, {:.2f} % (limit {:g} %)",
                  counts_[v.group].ore_diameter_mm, v.estimator, v.largest_se_pct, limit);
  if (stopped_by_rule_) {
    result_.stop_reason = fmt::format(
        "stopping rule met after {} strokes, at the check in the dwell; in the final tally {}{}",
        cuts, worst,
        v.met ? "" : ": what was still in the cutter at the check did not all end in the sample");
  } else {
    result_.stop_reason = fmt::format("max_cuts={} strokes struck{}; in the final tally {}", cuts,
                                      v.met ? "" : " without meeting the stopping rule", worst);
  }
}

// Feeds the belt every batch_dt until the feed stops.
absl::Status CutterRun::Feed(double t) {
  if (t >= feed_stop_) return absl::OkStatus();
  while (t >= next_batch_ && next_batch_ < feed_stop_) {
    CutterFeed::Batch batch = feed_->Next(feed_->InTheBed(sim_->particles()));
    if (batch.unplaced > 0) {
      return absl::InternalError(absl::StrFormat(
          "feed at t=%g s: %d particles found no place on the belt; feed_t_h=%g is more "
          "than this belt (belt_speed_m_s=%g) can carry in a %g m deep bed",
          t, batch.unplaced, p_.feed_t_h, p_.belt_speed_m_s, plant_.batch_height));
    }
    for (const ParticleInit& init : batch.particles) Register(init);
    if (absl::Status s = sim_->AddParticles(batch.particles); !s.ok()) return s;
    next_batch_ += plant_.batch_dt;
  }
  return absl::OkStatus();
}

// What is still in the domain at the end: sample if in the cutter body (held if at rest
// there), otherwise in flight, on the lips if there. Absorbed particles may still be
// simulated (they leave at the next list rebuild); every particle still active must be.
void CutterRun::AccountForTheRemaining() {
  const ParticleStore& ps = sim_->particles();
  const double xc = track_.X(sim_->time());
  active_ids_ = std::count(fate_.begin(), fate_.end(), Fate::kActive);
  for (size_t k = 0; k < ps.size(); ++k) active_in_store_ += fate_[ps.id[k]] == Fate::kActive;
  held_at_end_.assign(fate_.size(), 0);
  for (size_t k = 0; k < ps.size(); ++k) {
    const uint32_t id = ps.id[k];
    if (fate_[id] != Fate::kActive) continue;  // absorbed at the last check
    const Vec3& x = ps.position[k];
    const uint8_t g = ps.size_group[k];
    const double mass = counts_[g].particle_mass_kg;
    if (InCutterBody(shape_, x, ps.radius[k], xc)) {
      // Sample either way; held only if it has come to rest (it would not drain).
      fate_[id] = Fate::kSample;
      ++counts_[g].sample;
      ++Stroke(SampleStroke(id, sim_->time()), g).sample;
      if (ps.velocity[k].norm() < 0.05) {
        ++counts_[g].sample_held;
        held_at_end_[id] = 1;
        held_body_ += mass;
      } else {
        draining_ += mass;
      }
    } else {
      ++counts_[g].in_flight;
      if (std::abs(x.x() - xc) < shape_.reach() + ps.radius[k] &&
          std::abs(x.y()) < shape_.half_length + ps.radius[k] &&
          x.z() > -shape_.lip_dz - ps.radius[k] && x.z() < 2.0 * d_max_) {
        ++counts_[g].on_lips;
        held_lips_ += mass;
      }
    }
  }
}

void CutterRun::Tally() {
  for (size_t g = 0; g < counts_.size(); ++g) counts_[g].mouth = mouth_->counts(g);
  double window = 0.0;  // total time the aperture spent over the stream
  for (const auto& [from, to] : track_.plan().windows) window += to - from;
  const int cuts = static_cast<int>(track_.plan().windows.size());
  // The ideal composite: Q W / V for each of the cuts, with Q the lot's mass flow.
  const double ideal_exposure_s = cuts * (2.0 * shape_.half_aperture) / drive_.speed;
  const std::vector<std::vector<StrokeCounts>> strokes = StrokesWithMouth();
  CutterTally tally = TallyCutter(counts_, window, ideal_exposure_s, strokes);
  DescribeTheStop(strokes);
  std::string balance_note = std::move(tally.unbalanced_groups);
  balance_note += StrokesThatDoNotAddUp(strokes, counts_);
  if (active_ids_ != active_in_store_) {
    balance_note += fmt::format("{} particles were never removed but only {} are still simulated; ",
                                active_ids_, active_in_store_);
  }
  CutterResult& r = result_;
  r.groups = std::move(tally.groups);
  r.lot_mass_kg = tally.lot_mass_kg;
  r.sample_mass_kg = tally.sample_mass_kg;
  r.ideal_increment_kg = tally.ideal_increment_kg;
  r.lot_grade_g_t = tally.lot_grade_g_t;
  r.sample_grade_g_t = tally.sample_grade_g_t;
  r.grade_bias_pct = tally.grade_bias_pct;
  r.held_in_cutter_kg = held_body_;
  r.draining_kg = draining_;
  r.held_on_lips_kg = held_lips_;
  r.held_mass_kg = held_body_ + held_lips_;
  r.peak_held_on_lips_kg = peak_riding_;
  r.mean_held_on_lips_kg = riding_samples_ > 0 ? riding_sum_ / riding_samples_ : 0.0;
  r.obstructed = r.held_mass_kg > 0.05 * r.ideal_increment_kg ||
                 r.mean_held_on_lips_kg > 0.02 * r.ideal_increment_kg;
  r.overflowed = fill_top_at_cut_end_ > -d_max_;
  r.mass_balance_ok = balance_note.empty();
  r.mass_balance_note = r.mass_balance_ok ? "every inserted particle accounted for" : balance_note;
  r.cuts = cuts;
  r.lot_window_s = window;
  for (const GroupCounts& c : counts_) r.particles_inserted += c.inserted;
  r.steps = sim_->step_count();
  r.peak_particles = peak_particles_;
  r.simulated_time_s = sim_->time();
  r.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
}

ParticleTally CutterRun::TallyOf(uint32_t id) const {
  ParticleTally t;
  t.in_lot = in_lot_[id] != 0;
  switch (fate_[id]) {
    case Fate::kActive:
      t.fate = t.in_lot ? ParticleFate::kLot : ParticleFate::kInFlight;
      break;
    case Fate::kSample:
      t.fate = id < held_at_end_.size() && held_at_end_[id] ? ParticleFate::kHeld
                                                            : ParticleFate::kSample;
      break;
    case Fate::kReject:
      t.fate = ParticleFate::kReject;
      break;
    case Fate::kLeft:
      t.fate = ParticleFate::kLeft;
      break;
  }
  return t;
}

absl::Status CutterRun::WriteFrame() {
  std::vector<RetiredParticle> shown = retired_;
  const double xc = track_.X(sim_->time());
  for (size_t k = 0; k < shown.size(); ++k) {
    if (shown[k].tally.fate == ParticleFate::kSample)
      shown[k].position.x() += xc - retired_cutter_x_[k];
  }
  ParticleFrameExtras extras;
  extras.tally = [this](uint32_t id) { return TallyOf(id); };
  extras.ore_diameter_mm = ore_diameter_mm_;
  extras.retired = &shown;
  return vtk_->Write(*sim_, extras);
}

}  // namespace

absl::StatusOr<CutterResult> RunCutterParked(const CutterParams& params,
                                             const std::function<void(double)>& progress,
                                             double park_offset_m, double* park_shortfall_m) {
  CutterRun run(params, progress, park_offset_m, park_shortfall_m);
  return run.Run();
}

}  // namespace dem::scenario
