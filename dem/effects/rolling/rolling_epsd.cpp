// rolling_epsd: Ai et al.'s type C elastic-plastic spring rolling resistance (LIGGGHTS'
// epsd), its registration and its analytic case.
#include <cmath>

#include "absl/strings/str_format.h"
#include "dem/effects/effect.h"
#include "dem/effects/lanes.h"
#include "dem/validation/experiments.h"

namespace dem {
namespace {

const EffectInfo& Info() {
  static const EffectInfo info{
      .name = "rolling_epsd",
      .slot = Slot::kRolling,
      .scope = Scope::kBoth,
      .summary = "elastic-plastic spring (type C): M = M_prev - Kr wt dt, Kr = rK Knl R*^2 (or LIGGGHTS' "
                 "epsd 2.25 Knl mu_r^2 R*^2), capped at mu_r R* F; optional dashpot eta_r 2 sqrt(I_r Kr), I_r the spheres' inertia about "
                 "the contact point in series",
      .citation = "Ai, Chen, Rotter & Ooi (2011) Powder Technol. 206:269 (model C)",
      .params =
          {
              {.name = "mu_r", .unit = "-", .description = "rolling friction coefficient",
               .default_value = 0.3, .min = 0.0, .max = 10.0, .required = true,
               .role = kRollingFriction, .diagnose = Span{0.02, 1.0}},
              {.name = "stiffness_ratio", .unit = "-", .description = "rK in Kr = rK Knl R*^2",
               .default_value = 1.0, .min = 1e-3, .max = 10.0},
              {.name = "damping_ratio", .unit = "-",
               .description = "eta_r of the rolling dashpot (0: none, Rocky)",
               .default_value = 0.0, .min = 0.0, .max = 10.0, .diagnose = Span{0.0, 1.0}},
              {.name = "stiffness", .unit = "-", .description = "rolling stiffness rule",
               .max = 1, .choices = {"tangential", "epsd"}},
          },
      .history_size = 3,
      .odd_history = {0, 1, 2},
      .reads = {{Handoff::kNormalStiffness, ""}, {Handoff::kFrictionLoad, ""}},
  };
  return info;
}

enum StiffnessRule { kTangential = 0, kEpsd = 1 };

struct PairConstants {
  double mu_r, stiffness_ratio, damping_ratio;
  int rule;
};

// Ai et al. (2011, eq. 17) and LIGGGHTS' epsd damp rolling with the inertia of each sphere
// about the contact point, I + m r^2 = 1.4 m r^2, combined in series (a wall: the sphere's
// alone), not with the reduced inertia about the centres, which is 3.5 times smaller.
double ContactPointInertia(const ContactBlock& b, int k) {
  const double about_i = 1.4 * b.mass_i[k] * b.radius_i[k] * b.radius_i[k];
  if (b.is_wall[k]) return about_i;
  const double about_j = 1.4 * b.mass_j[k] * b.radius_j[k] * b.radius_j[k];
  return about_i * about_j / (about_i + about_j);
}

class RollingEpsd final : public ContactEffect {
 public:
  explicit RollingEpsd(std::vector<PairConstants> pairs) : pairs_(std::move(pairs)) {}

  void Compute(ContactBlock& b) const override {
    int k = 0;
    // Two SSE2 lanes lose here (docs/performance.md, "Contact effects in lanes"): a lane
    // group's long chain of roots and divisions fills the reorder window that, contact by
    // contact, overlaps several chains.
    if constexpr (lanes::kWidth >= 4) {
      for (; k + lanes::kWidth <= b.count; k += lanes::kWidth) ComputeLanes(b, k);
    }
    for (; k < b.count; ++k) ComputeOne(b, k);
  }

  // The law, one contact: the reference the lanes reproduce bit for bit.
  void ComputeOne(ContactBlock& b, int k) const {
    double* h = b.history[k] + history_offset_;  // spring torque on i, N m
    if (b.overlap[k] <= 0.0) {
      h[0] = h[1] = h[2] = 0.0;
      b.rolling_torque[k].setZero();
      return;
    }
    const PairConstants& c = pairs_[b.pair_type[k]];
    const Vec3& n = b.normal[k];
    const double r_star = b.reduced_radius[k];
    const double kr = c.rule == kTangential
                          ? c.stiffness_ratio * b.normal_stiffness[k] * r_star * r_star
                          : 2.25 * b.normal_stiffness[k] * c.mu_r * c.mu_r * r_star * r_star;
    Vec3 spring(h[0], h[1], h[2]);
    spring -= spring.dot(n) * n;
    spring -= kr * b.dt * b.rolling_velocity[k];
    const double cap = c.mu_r * r_star * b.friction_load[k];
    const double spring_sq = spring.squaredNorm();
    Vec3 total = spring;
    if (spring_sq > cap * cap) {
      spring *= cap / std::sqrt(spring_sq);
      total = spring;
    } else if (c.damping_ratio > 0.0) {
      total -=
          c.damping_ratio * 2.0 * std::sqrt(ContactPointInertia(b, k) * kr) * b.rolling_velocity[k];
    }
    h[0] = spring.x();
    h[1] = spring.y();
    h[2] = spring.z();
    b.rolling_torque[k] = total;
  }

  // Contacts k to k + kWidth - 1: ComputeOne's operations in its order, its branches made
  // selections. A group in which any pair type has a rolling dashpot is left to ComputeOne.
  void ComputeLanes(ContactBlock& b, int k) const {
    using lanes::Doubles, lanes::kWidth;
    auto constants = [&](int l) -> const PairConstants& { return pairs_[b.pair_type[k + l]]; };
    for (int l = 0; l < kWidth; ++l) {
      if (constants(l).damping_ratio > 0.0) {
        for (int m = 0; m < kWidth; ++m) ComputeOne(b, k + m);
        return;
      }
    }
    auto record = [&](int l) { return b.history[k + l] + history_offset_; };
    const Doubles mu_r = lanes::Gather([&](int l) { return constants(l).mu_r; });
    const Doubles ratio = lanes::Gather([&](int l) { return constants(l).stiffness_ratio; });
    const lanes::Mask epsd = lanes::MaskOf([&](int l) { return constants(l).rule != kTangential; });
    const Doubles r_star = lanes::Load(b.reduced_radius + k);
    const Doubles knl = lanes::Load(b.normal_stiffness + k);
    const Doubles kr = lanes::Select(epsd, 2.25 * knl * mu_r * mu_r * r_star * r_star,
                                     ratio * knl * r_star * r_star);
    lanes::Triple spring = lanes::GatherTriple(record);
    const lanes::Triple n = lanes::GatherTriple([&](int l) { return b.normal[k + l].data(); });
    const lanes::Triple w =
        lanes::GatherTriple([&](int l) { return b.rolling_velocity[k + l].data(); });
    const Doubles along_n = lanes::Dot(spring, n);
    const Doubles kr_dt = kr * b.dt;
    spring = {spring.x - along_n * n.x, spring.y - along_n * n.y, spring.z - along_n * n.z};
    spring = {spring.x - kr_dt * w.x, spring.y - kr_dt * w.y, spring.z - kr_dt * w.z};
    const Doubles cap = mu_r * r_star * lanes::Load(b.friction_load + k);
    const Doubles spring_sq = lanes::Dot(spring, spring);
    const lanes::Mask sliding = lanes::Less(cap * cap, spring_sq);
    // A root and a division a lane, spent only on a group in which a contact slips.
    if (lanes::Any(sliding)) {
      const Doubles scale = cap / lanes::Sqrt(spring_sq);
      auto capped = [&](Doubles s) { return lanes::Select(sliding, s * scale, s); };
      spring = {capped(spring.x), capped(spring.y), capped(spring.z)};
    }
    const lanes::Mask apart = lanes::LessEqual(lanes::Load(b.overlap + k), lanes::Zero());
    auto touching = [&](Doubles s) { return lanes::Select(apart, lanes::Zero(), s); };
    const lanes::Triple kept = {touching(spring.x), touching(spring.y), touching(spring.z)};
    for (int l = 0; l < kWidth; ++l) {
      double* h = record(l);
      h[0] = kept.x[l];
      h[1] = kept.y[l];
      h[2] = kept.z[l];
      b.rolling_torque[k + l] = Vec3(kept.x[l], kept.y[l], kept.z[l]);
    }
  }

 private:
  std::vector<PairConstants> pairs_;
};

std::unique_ptr<ContactEffect> Make(const BindContext&, const std::vector<ParamValues>& values) {
  std::vector<PairConstants> pairs;
  pairs.reserve(values.size());
  for (const ParamValues& pair : values) {
    const NamedValues v(Info(), pair);
    pairs.push_back({.mu_r = v["mu_r"],
                     .stiffness_ratio = v["stiffness_ratio"],
                     .damping_ratio = v["damping_ratio"],
                     .rule = v.Choice("stiffness")});
  }
  return std::make_unique<RollingEpsd>(std::move(pairs));
}

std::vector<ValidationRecord> RollingSlopeAndStop() {
  const double mu_r = 0.2, g = 9.81;
  std::vector<ValidationRecord> out;
  const std::string tail = absl::StrFormat("tangential=coulomb_spring(mu_s=1) rolling=rolling_epsd(mu_r=%g)", mu_r);
  double travelled = 0.0;
  SlopeAcceleration(tail, std::atan(0.9 * mu_r), false, &travelled);
  out.push_back(Check("rolling_epsd_rests_below_tan_mu_r", 0.0, travelled, 1e-5, "m"));
  // Above the limit the capped torque mu_r r F_n brakes the roll: a = 5/7 g (sin b - mu_r cos b).
  const double b = std::atan(2.0 * mu_r);
  const double expected = 5.0 / 7.0 * g * (std::sin(b) - mu_r * std::cos(b));
  out.push_back(Check("rolling_epsd_rolls_above_tan_mu_r_acceleration", expected,
                      SlopeAcceleration(tail, b, false), 0.05 * expected, "m/s^2"));
  out.push_back(RollingStopCheck("rolling_epsd"));
  return out;
}

}  // namespace

EffectEntry RollingEpsdEffect() {
  return {Info(), {.make_contact = Make}, {"rolling_epsd_slope_and_stop", RollingSlopeAndStop}};
}

}  // namespace dem
