// coulomb_spring: the incremental tangential spring capped by Coulomb's law, its
// registration and its analytic case.
#include <cmath>

#include "absl/strings/str_format.h"
#include "dem/effects/effect.h"
#include "dem/effects/lanes.h"
#include "dem/validation/experiments.h"

namespace dem {
namespace {

const EffectInfo& Info() {
  static const EffectInfo info{
      .name = "coulomb_spring",
      .slot = Slot::kTangential,
      .scope = Scope::kBoth,
      .summary = "incremental spring: the stored force turned into the current tangent plane (rotate keeps "
                 "its magnitude, project drops the normal part), Ft = Ft_prev - rK Knl vt dt, capped at "
                 "mu_s F (then held at mu_d F); optional dashpot -gn vt while sticking (LIGGGHTS)",
      .citation = "Cundall & Strack (1979) Geotechnique 29:47; Rocky DEM technical manual",
      .params =
          {
              {.name = "stiffness_ratio", .unit = "-", .description = "rK = Kt / Knl",
               .default_value = 1.0, .min = 1e-3, .max = 10.0},
              {.name = "mu_s", .unit = "-", .description = "static (sliding) friction coefficient",
               .default_value = 0.5, .min = 0.0, .max = 10.0, .required = true,
               .role = kSlidingFriction, .diagnose = Span{0.1, 1.2}},
              {.name = "mu_d", .unit = "-",
               .description = "dynamic friction coefficient (default: mu_s)",
               .default_value = 0.5, .min = 0.0, .max = 10.0, .follows = "mu_s"},
              {.name = "dashpot", .unit = "-",
               .description = "tangential damping gamma_t = gamma_n while sticking",
               .max = 1, .choices = {"off", "on"}},
              {.name = "spring_update", .unit = "-",
               .description = "how the stored spring follows the tangent plane",
               .max = 1, .choices = {"rotate", "project"}},
          },
      .history_size = 3,
      .odd_history = {0, 1, 2},
      .reads = {{Handoff::kNormalStiffness, ""},
                {Handoff::kNormalDamping, "dashpot"},
                {Handoff::kFrictionLoad, ""}},
  };
  return info;
}

enum SpringUpdate { kRotate = 0, kProject = 1 };

struct PairConstants {
  double stiffness_ratio, mu_s, mu_d;
  bool dashpot;
  int update;
};

// Keeps the stored spring force in the current tangent plane: 'rotate' keeps its
// magnitude (Rocky), 'project' drops the normal component (LIGGGHTS).
inline Vec3 IntoTangentPlane(const Vec3& force, const Vec3& n, int update) {
  const Vec3 projected = force - force.dot(n) * n;
  if (update == kProject) return projected;
  const double projected_sq = projected.squaredNorm();
  if (projected_sq <= 0.0) return projected;
  return projected * std::sqrt(force.squaredNorm() / projected_sq);
}

class CoulombSpring final : public ContactEffect {
 public:
  explicit CoulombSpring(std::vector<PairConstants> pairs) : pairs_(std::move(pairs)) {}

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
    double* h = b.history[k] + history_offset_;  // spring force on i, N
    if (b.overlap[k] <= 0.0) {
      h[0] = h[1] = h[2] = 0.0;
      b.tangential_force[k].setZero();
      return;
    }
    const PairConstants& c = pairs_[b.pair_type[k]];
    const Vec3& n = b.normal[k];
    const Vec3& slip = b.tangential_velocity[k];
    const double kt = c.stiffness_ratio * b.normal_stiffness[k];
    Vec3 spring = IntoTangentPlane(Vec3(h[0], h[1], h[2]), n, c.update) - kt * b.dt * slip;
    const double cap_static = c.mu_s * b.friction_load[k];
    const double spring_sq = spring.squaredNorm();
    Vec3 total;
    if (spring_sq > cap_static * cap_static) {
      // Sliding: the spring stays stretched at the dynamic limit, no dashpot.
      const double cap_dynamic = c.mu_d * b.friction_load[k];
      spring *= cap_dynamic / std::sqrt(spring_sq);
      total = spring;
    } else {
      total = spring;
      if (c.dashpot) total -= b.normal_damping[k] * slip;
    }
    h[0] = spring.x();
    h[1] = spring.y();
    h[2] = spring.z();
    b.tangential_force[k] = total;
  }

  // Contacts k to k + kWidth - 1: ComputeOne's operations in its order, its branches made
  // selections: both spring updates for every lane, the dynamic cap and the dashpot for a
  // group in which some lane needs them.
  void ComputeLanes(ContactBlock& b, int k) const {
    using lanes::Doubles, lanes::Mask, lanes::Select, lanes::Triple;
    auto constants = [&](int l) -> const PairConstants& { return pairs_[b.pair_type[k + l]]; };
    auto record = [&](int l) { return b.history[k + l] + history_offset_; };
    auto flag = [&](auto of) { return lanes::MaskOf([&](int l) { return of(constants(l)); }); };
    const Mask project = flag([](const PairConstants& c) { return c.update == kProject; });
    const Mask dashpot = flag([](const PairConstants& c) { return c.dashpot; });
    const Triple stored = lanes::GatherTriple(record);
    const Triple n = lanes::GatherTriple([&](int l) { return b.normal[k + l].data(); });
    const Triple slip =
        lanes::GatherTriple([&](int l) { return b.tangential_velocity[k + l].data(); });
    // IntoTangentPlane.
    const Doubles along_n = lanes::Dot(stored, n);
    const Triple projected = {stored.x - along_n * n.x, stored.y - along_n * n.y,
                              stored.z - along_n * n.z};
    const Doubles projected_sq = lanes::Dot(projected, projected);
    const Doubles keep = lanes::Sqrt(lanes::Dot(stored, stored) / projected_sq);
    const Mask unturned = lanes::LessEqual(projected_sq, lanes::Zero());
    auto turned = [&](Doubles p) { return Select(project, p, Select(unturned, p, p * keep)); };
    const Doubles kt_dt = lanes::Gather([&](int l) { return constants(l).stiffness_ratio; }) *
                          lanes::Load(b.normal_stiffness + k) * b.dt;
    Triple spring = {turned(projected.x) - kt_dt * slip.x, turned(projected.y) - kt_dt * slip.y,
                     turned(projected.z) - kt_dt * slip.z};
    const Doubles load = lanes::Load(b.friction_load + k);
    const Doubles cap_static = lanes::Gather([&](int l) { return constants(l).mu_s; }) * load;
    const Doubles spring_sq = lanes::Dot(spring, spring);
    const Mask sliding = lanes::Less(cap_static * cap_static, spring_sq);
    // A root and a division a lane, spent only on a group in which a contact slides.
    if (lanes::Any(sliding)) {
      const Doubles scale =
          lanes::Gather([&](int l) { return constants(l).mu_d; }) * load / lanes::Sqrt(spring_sq);
      spring = {Select(sliding, spring.x * scale, spring.x),
                Select(sliding, spring.y * scale, spring.y),
                Select(sliding, spring.z * scale, spring.z)};
    }
    Triple force = spring;
    if (lanes::Any(dashpot)) {
      const Doubles damping = lanes::Load(b.normal_damping + k);
      auto damped = [&](Doubles s, Doubles v) {
        return Select(sliding, s, Select(dashpot, s - damping * v, s));
      };
      force = {damped(spring.x, slip.x), damped(spring.y, slip.y), damped(spring.z, slip.z)};
    }
    const Mask apart = lanes::LessEqual(lanes::Load(b.overlap + k), lanes::Zero());
    auto touching = [&](Doubles s) { return Select(apart, lanes::Zero(), s); };
    spring = {touching(spring.x), touching(spring.y), touching(spring.z)};
    force = {touching(force.x), touching(force.y), touching(force.z)};
    for (int l = 0; l < lanes::kWidth; ++l) {
      double* h = record(l);
      h[0] = spring.x[l];
      h[1] = spring.y[l];
      h[2] = spring.z[l];
      b.tangential_force[k + l] = Vec3(force.x[l], force.y[l], force.z[l]);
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
    pairs.push_back({.stiffness_ratio = v["stiffness_ratio"],
                     .mu_s = v["mu_s"],
                     .mu_d = v["mu_d"],
                     .dashpot = v.On("dashpot"),
                     .update = v.Choice("spring_update")});
  }
  return std::make_unique<CoulombSpring>(std::move(pairs));
}

std::vector<ValidationRecord> InclineFriction() {
  const double mu = 0.5, g = 9.81;
  std::vector<ValidationRecord> out;
  const std::string friction = absl::StrFormat("tangential=coulomb_spring(mu_s=%g)", mu);
  for (double degrees : {35.0, 45.0}) {
    const double b = degrees * kDegree;
    const double expected = g * (std::sin(b) - mu * std::cos(b));
    out.push_back(Check(absl::StrFormat("incline_slide_acceleration_%gdeg", degrees), expected,
                        SlopeAcceleration(friction, b, true), 0.02 * expected, "m/s^2"));
  }
  double travelled = 0.0;
  SlopeAcceleration(friction, 20.0 * kDegree, true, &travelled);
  out.push_back(Check("incline_stick_displacement_20deg", 0.0, travelled, 1e-5, "m"));
  // A free sphere rolls without slipping when tan b < 7/2 mu: a = 5/7 g sin b.
  const double b = 20.0 * kDegree;
  const double rolling = 5.0 / 7.0 * g * std::sin(b);
  out.push_back(Check("incline_roll_acceleration_20deg", rolling, SlopeAcceleration(friction, b, false),
                      0.02 * rolling, "m/s^2"));
  return out;
}

}  // namespace

EffectEntry CoulombSpringEffect() {
  return {Info(), {.make_contact = Make}, {"incline_coulomb_spring", InclineFriction}};
}

}  // namespace dem
