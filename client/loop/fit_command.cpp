// `crosscut fit`: one candidate added to a model and its strength estimated by simulation:
// the signature's surrogate gives the start (and the re-tuned knobs), then rounds of three
// simulated strengths and a parabola through their chi^2 refine it until chi^2 stops
// falling. The result is saved as a new model version and compared, so the chi^2 it
// reports is simulated.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/loop/compare.h"
#include "client/loop/loop_internal.h"
#include "fmt/format.h"
#include "server/convert_loop.h"

namespace crosscut::loop_detail {
namespace {

constexpr int kMaxRounds = 4;
constexpr double kFirstHalfWidth = 0.1;  // on the knob's [-1, 1] coordinate
constexpr int kMaxWidenings = 2;         // rounds that found a plateau and widened

// "adhesion_wall" or "adhesion_wall(f=0.3)": the name, and the knob's starting value.
struct AddedEffect {
  std::string name;
  std::optional<double> start;
};

absl::StatusOr<AddedEffect> ParseAdd(const std::string& text) {
  AddedEffect out;
  const size_t open = text.find('(');
  out.name = text.substr(0, open);
  if (open == std::string::npos) return out;
  const size_t eq = text.find('=', open);
  const size_t close = text.rfind(')');
  char* end = nullptr;
  const std::string value =
      eq == std::string::npos || close == std::string::npos ? "" : text.substr(eq + 1, close - eq - 1);
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size() || close + 1 != text.size() ||
      !std::isfinite(v)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "--add=%s must be an effect's name or NAME(parameter=value), e.g. adhesion_wall(f=0.3)",
        text));
  }
  out.start = v;
  return out;
}

// The knobs named by --retune: a role (sliding_friction), a parameter (mu_s) or
// effect.parameter; unknown names are refused with the model's knobs.
absl::StatusOr<std::vector<RetuneKnob>> NamedKnobs(const std::vector<RetuneKnob>& all,
                                                   const std::vector<std::string>& names) {
  std::vector<RetuneKnob> out;
  std::vector<std::string> known;
  for (const RetuneKnob& k : all) known.push_back(k.effect + "." + k.parameter);
  for (const std::string& name : names) {
    bool found = false;
    for (const RetuneKnob& k : all) {
      if (name == k.role || name == k.parameter || name == k.effect + "." + k.parameter) {
        out.push_back(k);
        found = true;
      }
    }
    if (!found) {
      const std::string closest = dem::ClosestName(name, known);
      return absl::InvalidArgumentError(absl::StrFormat(
          "--retune: %s must be one of the model's calibrated parameters: %s%s", name,
          known.empty() ? "(none)" : dem::JoinNames(known),
          closest.empty() ? "" : "; did you mean '" + closest + "'?"));
    }
  }
  return out;
}

struct Simulated {
  double x = 0.0, chi2 = 0.0;
};

// chi^2 of the model at each coordinate (one sweep), the knobs at `retune`.
absl::StatusOr<std::vector<Simulated>> SimulateAt(ServiceSession& session, const LoopCommands& c,
                                                  const SignatureStudy& study,
                                                  const Candidate& cand, const Diagnosis& d,
                                                  const std::vector<double>& xs,
                                                  const std::vector<double>& retune, int* rc) {
  std::vector<std::string> specs;
  for (double x : xs) {
    absl::StatusOr<std::string> spec =
        ModelAtPoint(study.model, &cand, KnobStrength(cand, x), study.knobs, retune);
    if (!spec.ok()) return spec.status();
    specs.push_back(*spec);
  }
  int64_t sweep_id = 0;
  absl::StatusOr<v1::JobList> jobs = RunSweep(
      session,
      ModelsAtRowsYaml(study.rows, specs, absl::StrFormat("fit %s + %s", c.model, cand.name),
                       c.scale, c.replicates),
      "fit", c.quiet, &sweep_id, rc);
  if (!jobs.ok()) return jobs.status();
  std::vector<Simulated> out;
  for (size_t k = 0; k < xs.size(); ++k) {
    const std::vector<double> means = MeansAt(study.rows, specs[k], *jobs);
    double chi2 = 0.0;
    for (size_t i = 0; i < study.drows.size(); ++i) {
      if (!study.drows[i].is_measured) continue;
      if (!std::isfinite(means[i])) {
        return absl::FailedPreconditionError(absl::StrFormat(
            "at %s = %g the runs gave no value for %s", cand.parameter, KnobStrength(cand, xs[k]),
            study.drows[i].label));
      }
      chi2 += std::pow((means[i] - study.drows[i].measured) / d.sigma[i], 2);
    }
    out.push_back({xs[k], chi2});
  }
  return out;
}

// The vertex and curvature of the parabola through three points (a2 <= 0: none).
std::pair<double, double> Parabola(const std::vector<Simulated>& p) {
  const double x0 = p[0].x, x1 = p[1].x, x2 = p[2].x;
  const double d01 = (p[1].chi2 - p[0].chi2) / (x1 - x0), d12 = (p[2].chi2 - p[1].chi2) / (x2 - x1);
  const double a2 = (d12 - d01) / (x2 - x0);
  const double a1 = d01 - a2 * (x0 + x1);
  return {a2 > 0 ? -a1 / (2.0 * a2) : std::nan(""), a2};
}

// Rounds of three simulated coordinates around the best so far; each parabola's vertex is
// the next centre (held within two half-widths); ends when the best chi^2 falls by less than
// 1 % or 0.5, whichever is more.
}  // namespace

absl::StatusOr<Refined> RefineStrength(ServiceSession& session, const LoopCommands& c,
                                       const SignatureStudy& study, const Candidate& cand,
                                       const Diagnosis& d, double start,
                                       const std::vector<double>& retune, int* rc) {
  const char* tool = c.fit != nullptr && c.fit->parsed() ? "fit" : "diagnose";
  Refined best{start, std::numeric_limits<double>::infinity()};
  double centre = start, h = kFirstHalfWidth;
  int widened = 0;
  for (int round = 1; round <= kMaxRounds + widened; ++round) {
    const double lo = std::max(-1.0, centre - h), hi = std::min(1.0, centre + h);
    absl::StatusOr<std::vector<Simulated>> points =
        SimulateAt(session, c, study, cand, d, {lo, 0.5 * (lo + hi), hi}, retune, rc);
    if (!points.ok()) return points.status();
    const Refined before = best;
    for (const Simulated& p : *points)
      if (p.chi2 < best.chi2) best.x = p.x, best.chi2 = p.chi2;
    const auto [vertex, a2] = Parabola(*points);
    if (a2 > 0) {
      const double slope = (KnobStrength(cand, hi) - KnobStrength(cand, lo)) / (hi - lo);
      best.strength_se = std::abs(slope) * std::sqrt(1.0 / a2);  // chi^2 up by 1 one SE away
    }
    if (!c.quiet)
      std::cerr << fmt::format("{}: round {}: {} = {} {} {} give chi^2 {} {} {}\n", tool, round,
                               cand.parameter, FormatFigure(KnobStrength(cand, (*points)[0].x)),
                               FormatFigure(KnobStrength(cand, (*points)[1].x)),
                               FormatFigure(KnobStrength(cand, (*points)[2].x)),
                               FormatFigure((*points)[0].chi2), FormatFigure((*points)[1].chi2),
                               FormatFigure((*points)[2].chi2));
    // A plateau (the three within 0.5 of each other) shows no way down: past a threshold a
    // law can stop acting more (a rolling resistance that keeps the sphere from rolling at
    // all). The bracket is widened fourfold about the same centre, up to twice, rather
    // than narrowed on nothing.
    const auto [least, most] =
        std::minmax({(*points)[0].chi2, (*points)[1].chi2, (*points)[2].chi2});
    if (most - least < 0.5 && widened < kMaxWidenings && h < 1.0) {
      ++widened;
      h = std::min(1.0, 4.0 * h);
      continue;
    }
    // The vertex is the next centre, or, when the rounds stop, the last point to run.
    const double next = std::clamp(
        std::isfinite(vertex) ? std::clamp(vertex, centre - 2 * h, centre + 2 * h) : best.x, -1.0,
        1.0);
    const bool settled =
        round > 1 + widened && before.chi2 - best.chi2 < std::max(0.5, 0.01 * before.chi2);
    centre = next;
    if (settled) break;
    h *= 0.5;
  }
  // The last round's vertex may lie between its points: run it, keep it if it is better.
  absl::StatusOr<std::vector<Simulated>> last =
      SimulateAt(session, c, study, cand, d, {centre}, retune, rc);
  if (!last.ok()) return last.status();
  const bool better = (*last)[0].chi2 < best.chi2;
  if (better) best.x = centre, best.chi2 = (*last)[0].chi2;
  if (!c.quiet)
    std::cerr << fmt::format("{}: the last vertex: {} = {} gives chi^2 {}{}\n", tool,
                             cand.parameter, FormatFigure(KnobStrength(cand, centre)),
                             FormatFigure((*last)[0].chi2), better ? ", the best" : "");
  return best;
}

absl::StatusOr<FitResult> FitInSession(ServiceSession& session, const LoopCommands& c, int* rc) {
  auto failed = [&](const absl::Status& status) {
    if (*rc == 0) *rc = FailWith("fit", status);
    return status;
  };
  absl::StatusOr<AddedEffect> added = ParseAdd(c.add_effect);
  if (!added.ok()) return failed(added.status());
  // Refused before any run, not after them.
  if (!IsPlainName(c.save_as)) {
    return failed(absl::InvalidArgumentError(absl::StrFormat(
        "--save=%s must be 1 to 100 letters, digits, '_', '.' or '-'", c.save_as)));
  }
  const PickCandidates pick = [&](const dem::ModelSpec& model, std::vector<Candidate>* candidates,
                                  std::vector<RetuneKnob>* knobs) {
    absl::StatusOr<std::vector<Candidate>> one =
        SelectCandidates(ListCandidates(model), {added->name}, {});
    if (!one.ok()) return one.status();
    absl::StatusOr<std::vector<RetuneKnob>> named = NamedKnobs(RetuneKnobs(model), c.retune);
    if (!named.ok()) return named.status();
    *candidates = std::move(*one);
    *knobs = std::move(*named);
    return absl::OkStatus();
  };
  absl::StatusOr<SignatureStudy> study = StudySignatures(session, c, "fit", pick, rc);
  if (!study.ok()) return study.status();
  absl::StatusOr<Diagnosis> d = Diagnose(study->drows, study->signatures);
  if (!d.ok()) return failed(d.status());
  const Candidate& cand = study->candidates.front();
  const CandidateFit& surrogate = d->candidates.front();
  const double start = KnobCoordinate(
      cand, std::clamp(added->start.value_or(surrogate.strength), cand.span.lo, cand.span.hi));
  std::cerr << fmt::format("fit: the surrogate puts {} at {} (chi^2/dof {}); refining by runs\n",
                           cand.parameter, FormatFigure(surrogate.strength),
                           FormatFigure(surrogate.dof > 0 ? surrogate.chi2 / surrogate.dof
                                                          : std::nan("")));
  absl::StatusOr<Refined> best =
      RefineStrength(session, c, *study, cand, *d, start, surrogate.retune, rc);
  if (!best.ok()) return failed(best.status());
  FitResult out;
  out.candidate = cand;
  out.strength = KnobStrength(cand, best->x);
  out.strength_se = best->strength_se;
  absl::StatusOr<std::string> spec =
      ModelAtPoint(study->model, &cand, out.strength, study->knobs, surrogate.retune);
  if (!spec.ok()) return failed(spec.status());
  Client& client = session.client();
  v1::ModelVersion version;
  version.set_name(c.save_as);
  version.set_spec(*spec);
  version.set_parent(c.model);
  version.set_note(fmt::format("fit: {} + {} ({} = {} +/- {}) on {} at {} scale", c.model,
                               cand.name, cand.parameter, FormatFigure(out.strength),
                               FormatFigure(out.strength_se), c.measurements, c.scale));
  v1::ModelVersion saved;
  grpc::Status s = client.loop().SaveModelVersion(client.Context().get(), version, &saved);
  if (!s.ok()) {
    *rc = Fail("fit: --save", s, client.server());
    return absl::AbortedError("save");
  }
  std::cerr << fmt::format("fit: saved '{}' (parent '{}'): {} = {} +/- {}{}; comparing it\n",
                           c.save_as, c.model, cand.parameter, FormatFigure(out.strength),
                           FormatFigure(out.strength_se), UnitSuffix(cand.unit));
  LoopCommands compare = c;
  compare.model = c.save_as;
  absl::StatusOr<StoredComparison> stored = CompareAndStore(session, compare, rc);
  if (!stored.ok()) return stored.status();
  out.comparison = std::move(*stored);
  return out;
}

int RunFit(const LoopCommands& c) {
  std::unique_ptr<ServiceSession> session = OpenSession(c, "fit");
  if (!session) return 1;
  int rc = 0;
  absl::StatusOr<FitResult> fit = FitInSession(*session, c, &rc);
  if (!fit.ok()) return rc != 0 ? rc : 1;
  LoopCommands compare = c;
  compare.model = c.save_as;
  PrintComparison(*session, compare, fit->comparison);
  return 0;
}

}  // namespace crosscut::loop_detail
