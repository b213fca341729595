// hysteretic_linear: Walton and Braun's hysteretic spring (Rocky's default normal law),
// its registration and its analytic case.
#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "dem/effects/effect.h"
#include "dem/effects/lanes.h"
#include "dem/effects/normal/body_stiffness.h"
#include "dem/validation/experiments.h"

namespace dem {
namespace {

const EffectInfo& Info() {
  static const EffectInfo info{
      .name = "hysteretic_linear",
      .slot = Slot::kNormal,
      .scope = Scope::kBoth,
      .summary = "Walton-Braun hysteretic spring (Rocky's default): Knl = m_s K1 K2/(K1+K2), K = E L per "
                 "body (L its diameter; a wall the particle's), Knu = Knl/e^2, F = max(min(F_prev + "
                 "Knu (s - s_prev), Knl s), 0); no viscous term; history: previous force and overlap",
      .citation = "Walton & Braun (1986) J. Rheol. 30:949; Rocky DEM technical manual",
      .params =
          {
              {.name = "restitution", .unit = "-", .description = "coefficient of restitution e",
               .default_value = 0.3, .min = 0.01, .max = 1.0, .required = true,
               .diagnose = Span{0.1, 0.9}},
              {.name = "stiffness_multiplier", .unit = "-",
               .description = "scales the loading stiffness (numerical softening)",
               .default_value = 1.0, .min = 1e-6, .max = 1e3},
          },
      .history_size = 2,
      // No viscous term: it writes normal_damping = 0 but does not offer it, so that a
      // tangential dashpot asking for it is refused rather than silently undamped.
      .writes = {Handoff::kNormalStiffness, Handoff::kNormalForce},
  };
  return info;
}

struct PairConstants {
  double youngs_i, youngs_j;  // Pa
  double restitution;
  double inv_restitution_sq;
  double multiplier;
};

class HystereticLinear final : public NormalEffect {
 public:
  explicit HystereticLinear(std::vector<PairConstants> pairs) : pairs_(std::move(pairs)) {}

  double LoadingStiffness(const PairConstants& c, double radius_i, double radius_j) const {
    return c.multiplier * SeriesBodyStiffness(c.youngs_i, radius_i, c.youngs_j, radius_j);
  }

  void Compute(ContactBlock& b) const override {
    int k = 0;
    for (; k + lanes::kWidth <= b.count; k += lanes::kWidth) ComputeLanes(b, k);
    for (; k < b.count; ++k) ComputeOne(b, k);
  }

  // The law, one contact: the reference the lanes reproduce bit for bit.
  void ComputeOne(ContactBlock& b, int k) const {
    const PairConstants& c = pairs_[b.pair_type[k]];
    double* h = b.history[k] + history_offset_;  // [0] previous force, [1] previous overlap
    const double loading = LoadingStiffness(c, b.radius_i[k], b.radius_j[k]);
    const double unloading = loading * c.inv_restitution_sq;
    b.normal_stiffness[k] = loading;
    b.normal_damping[k] = 0.0;
    const double s = b.overlap[k];
    if (s <= 0.0) {
      h[0] = 0.0;
      h[1] = 0.0;
      b.normal_force[k] = 0.0;
      b.elastic_energy[k] = 0.0;
      return;
    }
    const double force = std::max(std::min(h[0] + unloading * (s - h[1]), loading * s), 0.0);
    h[0] = force;
    h[1] = s;
    b.normal_force[k] = force;
    // A division per contact, spent only when the simulation sums the energy.
    if (b.compute_energy) b.elastic_energy[k] = 0.5 * force * force / unloading;
  }

  // Contacts k to k + kWidth - 1: ComputeOne's operations in its order, without its branch (a
  // contact apart takes zeros by selection), so that the divisions of several contacts run
  // together and no branch is mispredicted on whether a pair touches.
  void ComputeLanes(ContactBlock& b, int k) const {
    using lanes::Doubles, lanes::kWidth;
    auto constants = [&](int l) -> const PairConstants& { return pairs_[b.pair_type[k + l]]; };
    auto record = [&](int l) { return b.history[k + l] + history_offset_; };
    const Doubles youngs_i = lanes::Gather([&](int l) { return constants(l).youngs_i; });
    const Doubles youngs_j = lanes::Gather([&](int l) { return constants(l).youngs_j; });
    const Doubles multiplier = lanes::Gather([&](int l) { return constants(l).multiplier; });
    const Doubles inv_restitution_sq =
        lanes::Gather([&](int l) { return constants(l).inv_restitution_sq; });
    const Doubles previous_force = lanes::Gather([&](int l) { return record(l)[0]; });
    const Doubles previous_overlap = lanes::Gather([&](int l) { return record(l)[1]; });
    // SeriesBodyStiffness, then LoadingStiffness's multiplier, as written there.
    const Doubles k_i = youngs_i * 2.0 * lanes::Load(b.radius_i + k);
    const Doubles k_j = youngs_j * 2.0 * lanes::Load(b.radius_j + k);
    const Doubles loading = multiplier * (k_i * k_j / (k_i + k_j));
    const Doubles unloading = loading * inv_restitution_sq;
    lanes::Store(b.normal_stiffness + k, loading);
    lanes::Store(b.normal_damping + k, lanes::Zero());
    const Doubles s = lanes::Load(b.overlap + k);
    const lanes::Mask apart = lanes::LessEqual(s, lanes::Zero());
    const Doubles zero = lanes::Zero();
    const Doubles loaded = lanes::Max(
        lanes::Min(previous_force + unloading * (s - previous_overlap), loading * s), zero);
    const Doubles force = lanes::Select(apart, zero, loaded);
    const Doubles overlap_kept = lanes::Select(apart, zero, s);
    lanes::Store(b.normal_force + k, force);
    if (b.compute_energy) {
      lanes::Store(b.elastic_energy + k,
                   lanes::Select(apart, zero, 0.5 * force * force / unloading));
    } else {
      for (int l = 0; l < kWidth; ++l)
        if (lanes::Lane(apart, l)) b.elastic_energy[k + l] = 0.0;
    }
    for (int l = 0; l < kWidth; ++l) {
      double* h = record(l);
      h[0] = force[l];
      h[1] = overlap_kept[l];
    }
  }

  double ResolvedTime(const PairProbe& p) const override {
    const PairConstants& c = pairs_[p.pair_type];
    return c.restitution * LoadingQuarterPeriod(p);
  }
  double ContactDuration(const PairProbe& p) const override {
    const PairConstants& c = pairs_[p.pair_type];
    return (1.0 + c.restitution) * LoadingQuarterPeriod(p);
  }

 private:
  double LoadingQuarterPeriod(const PairProbe& p) const {
    const PairConstants& c = pairs_[p.pair_type];
    const double radius_j = p.is_wall ? p.radius_i : p.radius_j;
    const double reduced_mass = p.is_wall ? p.mass_i : p.mass_i * p.mass_j / (p.mass_i + p.mass_j);
    return 0.5 * kPi * std::sqrt(reduced_mass / LoadingStiffness(c, p.radius_i, radius_j));
  }

  std::vector<PairConstants> pairs_;
};

std::unique_ptr<NormalEffect> Make(const BindContext& ctx, const std::vector<ParamValues>& values) {
  std::vector<PairConstants> pairs(values.size());
  for (int a = 0; a < ctx.material_count; ++a) {
    for (int b = 0; b < ctx.material_count; ++b) {
      const int t = ctx.PairType(a, b);
      const NamedValues v(Info(), values[t]);
      const double e = v["restitution"];
      pairs[t] = {.youngs_i = ctx.youngs_modulus[a],
                  .youngs_j = ctx.youngs_modulus[b],
                  .restitution = e,
                  .inv_restitution_sq = 1.0 / (e * e),
                  .multiplier = v["stiffness_multiplier"]};
    }
  }
  return std::make_unique<HystereticLinear>(std::move(pairs));
}

std::vector<ValidationRecord> RestitutionHysteretic() {
  std::vector<ValidationRecord> out;
  for (const char* geometry : {"sphere_wall", "equal_spheres", "unequal_spheres"}) {
    for (double e : {0.1, 0.3, 0.5, 0.9}) {
      const ImpactResult r = Impact("hysteretic_linear", e, geometry);
      const std::string tag = absl::StrFormat("%s_e%g", geometry, e);
      out.push_back(Check("restitution_rebound_ratio_" + tag, e, r.rebound_ratio, 0.01 * e, "-"));
      out.push_back(Check("restitution_residual_overlap_" + tag, (1 - e * e) * r.max_overlap,
                          r.residual_overlap, 0.01 * (1 - e * e) * r.max_overlap, "m"));
      out.push_back(Check("restitution_contact_time_" + tag, r.predicted_time, r.contact_time,
                          0.02 * r.predicted_time, "s"));
    }
  }
  return out;
}

}  // namespace

EffectEntry HystereticLinearEffect() {
  return {Info(), {.make_normal = Make}, {"restitution_hysteretic_linear", RestitutionHysteretic}};
}

}  // namespace dem
