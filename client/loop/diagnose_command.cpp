// `crosscut diagnose`: the signature sweep of every candidate at the measured conditions,
// then the figures of client/loop/diagnosis.h, printed and explained.
#include <algorithm>
#include <cmath>
#include <ctime>
#include <iostream>
#include <map>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/loop/candidates.h"
#include "client/loop/compare.h"
#include "client/loop/diagnosis.h"
#include "client/loop/loop_internal.h"
#include "client/loop/signature.h"
#include "client/report/loop_report.h"
#include "client/summary_stats.h"
#include "client/table.h"
#include "client/write_file.h"
#include "dem/scenarios/catalog.h"
#include "dem/scenarios/common.h"
#include "fmt/chrono.h"
#include "fmt/format.h"
#include "server/sweep_spec.h"

namespace crosscut::loop_detail {

using dem::scenario::Measurement;

// The diagnosis's rows, and the signatures cut to them: every measured row (one the model
// gives no value for at some design point is an error: the diagnosis cannot weigh it), and
// each unmeasured one whose noise can be told: a measured row's u for the same observable,
// else the model's own replicate sd there.
absl::StatusOr<std::vector<DiagnosedRow>> DiagnosisRows(const std::vector<Measurement>& rows,
                                                        const std::vector<SignatureRow>& all,
                                                        int replicates,
                                                        std::vector<Signature>* signatures,
                                                        std::vector<SignatureRow>* kept) {
  std::vector<DiagnosedRow> out;
  std::vector<size_t> keep;
  for (size_t i = 0; i < all.size(); ++i) {
    bool valued = true;
    for (const Signature& s : *signatures)
      for (const SignaturePoint& p : s.points) valued = valued && std::isfinite(p.mean[i]);
    const SignatureRow& r = all[i];
    if (r.measured >= 0) {
      if (!valued) {
        return absl::FailedPreconditionError(absl::StrFormat(
            "%s: some design point gives no value there (a bed that did not flow has no "
            "angle); leave the row out or narrow the candidates",
            r.Label()));
      }
      out.push_back({r.Label(), rows[r.measured].value, rows[r.measured].uncertainty(), true});
      keep.push_back(i);
      continue;
    }
    double u = std::nan("");
    for (const Measurement& m : rows)
      if (m.scenario == r.scenario && m.observable == r.observable) u = m.uncertainty();
    const double se = (*signatures)[0].points[0].se[i];
    if (!std::isfinite(u)) u = se * std::sqrt(static_cast<double>(replicates));
    if (!valued || !(u > 0)) continue;
    out.push_back({r.Label(), std::nan(""), u, false});
    keep.push_back(i);
  }
  kept->clear();
  for (size_t i : keep) kept->push_back(all[i]);
  for (Signature& s : *signatures) {
    for (SignaturePoint& p : s.points) {
      std::vector<double> mean, se;
      for (size_t i : keep) mean.push_back(p.mean[i]), se.push_back(p.se[i]);
      p.mean = std::move(mean);
      p.se = std::move(se);
    }
  }
  return out;
}

int FailWith(const std::string& what, const absl::Status& s) {
  std::cerr << what << ": " << s.message() << "\n";
  return s.code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
}

const Candidate& FindCandidate(const std::vector<Candidate>& candidates, const std::string& name) {
  for (const Candidate& c : candidates)
    if (c.name == name) return c;
  return candidates.front();
}

namespace {

std::string Num(double v) { return FormatFigure(v); }


double PerDof(double chi2, int64_t dof) { return dof > 0 ? chi2 / dof : std::nan(""); }

std::string RetuneText(const std::vector<RetuneKnob>& knobs, const std::vector<double>& values) {
  std::vector<std::string> parts;
  for (size_t j = 0; j < knobs.size(); ++j)
    parts.push_back(fmt::format("{} {}", knobs[j].parameter, Num(values[j])));
  return parts.empty() ? "-" : absl::StrJoin(parts, ", ");
}


// The verdict in words: the effect named with its strength, or why none is.
std::string VerdictText(const Diagnosis& d, const std::vector<Candidate>& candidates) {
  std::string out = VerdictName(d.verdict);
  if (d.verdict == Verdict::kEffect) {
    const CandidateFit& best = d.candidates.front();
    const Candidate& cand = FindCandidate(candidates, best.name);
    out += fmt::format(": {} ({} = {} +/- {}{})", best.name, cand.parameter, Num(best.strength),
                       Num(best.strength_se), UnitSuffix(cand.unit));
    if (!best.confused_with.empty())
      out += "; these measurements cannot tell it from " + absl::StrJoin(best.confused_with, ", ");
  } else if (d.verdict == Verdict::kNoneNeeded) {
    out += ": the model, re-tuned at most, is within the measurements' noise";
  } else {
    out += ": beyond noise, and no candidate brings it within: " + d.pattern;
  }
  return out;
}

void PrintDiagnosisTable(const LoopCommands& c, const Diagnosis& d,
                         const std::vector<Candidate>& candidates,
                         const std::vector<RetuneKnob>& knobs) {
  std::cout << fmt::format(
      "Model '{}' against '{}' at {} scale, {} replicates (paired seeds 1..{}), {} candidates\n",
      c.model, c.measurements, c.scale, c.replicates, c.replicates, candidates.size());
  std::cout << fmt::format("chi^2/dof as it is {} ({} rows); re-tuned ({}) {} (dof {})\n\n",
                           Num(PerDof(d.chi2_before, d.dof_before)), d.dof_before,
                           RetuneText(knobs, d.nested_retune),
                           Num(PerDof(d.chi2_nested, d.dof_nested)), d.dof_nested);
  Table t;
  t.columns = {"rank", "candidate", "strength", "re-tuned", "chi2/dof after", "by", "drop",
               "p (LR)", "p (F)", ""};
  int rank = 0;
  for (const CandidateFit& f : d.candidates) {
    const Candidate& cand = FindCandidate(candidates, f.name);
    t.rows.push_back({++rank, f.name,
                      fmt::format("{} = {} +/- {}{}", cand.parameter, Num(f.strength),
                                  Num(f.strength_se), UnitSuffix(cand.unit)),
                      RetuneText(knobs, f.retune), Num(PerDof(f.chi2, f.dof)),
                      std::string(f.verified ? "runs" : "surrogate"), Num(f.chi2_drop),
                      fmt::format("{:.2g}", f.lr_p), fmt::format("{:.2g}", f.f_p),
                      std::string(f.significant ? "significant" : "")});
  }
  t.Print(std::cout, Format::kTable);
  std::cout << fmt::format("\nSignificant: p (LR) below {:.2g} (0.01 shared over {} candidates) "
                           "and p (F) below 0.05.\n",
                           d.alpha, d.candidates.size());
  std::cout << "\nWhat the candidates verified by runs explain:\n";
  for (const CandidateFit& f : d.candidates)
    if (f.verified || f.significant) std::cout << "  - " << f.name << ": " << f.explains << "\n";
  std::cout << "\nVerdict: " << VerdictText(d, candidates) << "\n";
  if (!d.next_measurement.empty()) std::cout << "Next measurement: " << d.next_measurement << "\n";
}

// diagnose --report: the diagnosis's page (docs/report.md).
absl::Status WriteDiagnosisReport(const LoopCommands& c, const Diagnosis& d,
                                  const std::vector<Candidate>& candidates) {
  report::DiagnosisSummary s{.model = c.model, .measurements = c.measurements, .scale = c.scale,
                             .kernel_version = dem::scenario::KernelVersion(),
                             .replicates = c.replicates, .rows = d.rows,
                             .chi2_per_dof_before = PerDof(d.chi2_before, d.dof_before),
                             .verdict = VerdictText(d, candidates),
                             .next_measurement = d.next_measurement};
  for (const CandidateFit& f : d.candidates) {
    const Candidate& cand = FindCandidate(candidates, f.name);
    s.candidates.push_back({.name = f.name,
                            .strength = fmt::format("{} = {} +/- {}{}", cand.parameter, Num(f.strength),
                                                    Num(f.strength_se), UnitSuffix(cand.unit)),
                            .chi2_per_dof_after = PerDof(f.chi2, f.dof), .p_lr = f.lr_p, .p_f = f.f_p,
                            .significant = f.significant, .verified = f.verified,
                            .explains = f.verified || f.significant ? f.explains : ""});
  }
  return WriteFileWhole(c.report_path,
                        report::DiagnosisHtml(s, fmt::format("{:%Y-%m-%dT%H:%M:%SZ}", fmt::gmtime(std::time(nullptr)))),
                        "diagnose: --report");
}

void PrintDiagnosisJson(const LoopCommands& c, const Diagnosis& d,
                        const std::vector<Candidate>& candidates,
                        const std::vector<RetuneKnob>& knobs) {
  std::string items;
  for (const CandidateFit& f : d.candidates) {
    const Candidate& cand = FindCandidate(candidates, f.name);
    std::string parameters = fmt::format("\"{}\": {{\"value\": {}, \"se\": {}}}",
                                         JsonEscape(cand.effect + "." + cand.parameter),
                                         JsonNumber(f.strength), JsonNumber(f.strength_se));
    for (size_t j = 0; j < knobs.size(); ++j) {
      parameters += fmt::format(", \"{}\": {{\"value\": {}, \"se\": null}}",
                                JsonEscape(knobs[j].effect + "." + knobs[j].parameter),
                                JsonNumber(f.retune[j]));
    }
    std::vector<std::string> confused;
    for (const std::string& n : f.confused_with) confused.push_back("\"" + JsonEscape(n) + "\"");
    items += fmt::format(
        "{}\n    {{\"effect\": \"{}\", \"parameters\": {{{}}}, \"chi2_per_dof_after\": {}, "
        "\"verified\": {}, \"chi2_drop\": {}, \"p_value\": {}, \"f_p_value\": {}, "
        "\"significant\": {}, "
        "\"explains\": \"{}\", \"confused_with\": [{}]}}",
        items.empty() ? "" : ",", JsonEscape(f.name), parameters,
        JsonNumber(PerDof(f.chi2, f.dof)), f.verified ? "true" : "false", JsonNumber(f.chi2_drop),
        JsonNumber(f.lr_p),
        JsonNumber(f.f_p), f.significant ? "true" : "false", JsonEscape(f.explains),
        absl::StrJoin(confused, ", "));
  }
  std::cout << fmt::format(
      "{{\"model\": \"{}\", \"measurements\": \"{}\", \"scale\": \"{}\", \"replicates\": {}, "
      "\"chi2_per_dof_before\": {}, \"chi2_per_dof_retuned\": {}, \"verdict\": \"{}\", "
      "\"pattern\": \"{}\", \"candidates\": [{}\n], \"next_measurement\": \"{}\"}}\n",
      JsonEscape(c.model), JsonEscape(c.measurements), c.scale, c.replicates,
      JsonNumber(PerDof(d.chi2_before, d.dof_before)), JsonNumber(PerDof(d.chi2_nested, d.dof_nested)),
      VerdictName(d.verdict), JsonEscape(d.pattern), items, JsonEscape(d.next_measurement));
}

// The named fits run at their best point (one sweep), and the diagnosis re-assessed on
// those runs: the chi^2 after each is then simulated, not the surrogate's.
absl::Status Verify(ServiceSession& session, const LoopCommands& c, const SignatureStudy& study,
                    const std::vector<std::string>& which, const std::string& what, Diagnosis& d,
                    int* rc) {
  std::vector<std::string> names, specs;
  for (const CandidateFit& f : d.candidates) {
    if (std::find(which.begin(), which.end(), f.name) == which.end()) continue;
    absl::StatusOr<std::string> spec = ModelAtPoint(
        study.model, &FindCandidate(study.candidates, f.name), f.strength, study.knobs, f.retune);
    if (!spec.ok()) return spec.status();
    names.push_back(f.name);
    specs.push_back(*spec);
  }
  if (names.empty()) return absl::OkStatus();
  const std::string yaml = ModelsAtRowsYaml(
      study.rows, specs, absl::StrFormat("diagnose %s on %s: %s", c.model, c.measurements, what),
      c.scale, c.replicates);
  int64_t sweep_id = 0;
  absl::StatusOr<v1::JobList> jobs = RunSweep(session, yaml, "diagnose", c.quiet, &sweep_id, rc);
  if (!jobs.ok()) return jobs.status();
  std::map<std::string, std::vector<double>> simulated;
  for (size_t k = 0; k < names.size(); ++k)
    simulated[names[k]] = MeansAt(study.rows, specs[k], *jobs);
  return Reassess(d, study.drows, simulated);
}

// The first `count` fits of the ranking.
std::vector<std::string> LeadingFits(const Diagnosis& d, size_t count) {
  std::vector<std::string> names;
  for (size_t k = 0; k < d.candidates.size() && k < count; ++k)
    names.push_back(d.candidates[k].name);
  return names;
}
// The fits not yet run at their best point.
std::vector<std::string> UnverifiedFits(const Diagnosis& d) {
  std::vector<std::string> names;
  for (const CandidateFit& f : d.candidates)
    if (!f.verified) names.push_back(f.name);
  return names;
}

// The leading fit, verified but not within noise, may only be a surrogate's miss (a
// quadratic across a span that is steep at one end): its strength is refined by runs, as
// fit does, and the diagnosis re-assessed on the refined point's runs.
absl::Status RefineLeader(ServiceSession& session, const LoopCommands& c,
                          const SignatureStudy& study, Diagnosis& d, int* rc) {
  const CandidateFit& lead = d.candidates.front();
  if (d.verdict != Verdict::kUnexplained || lead.chi2_drop <= 0.0) return absl::OkStatus();
  const Candidate& cand = FindCandidate(study.candidates, lead.name);
  absl::StatusOr<Refined> refined =
      RefineStrength(session, c, study, cand, d, KnobCoordinate(cand, lead.strength), lead.retune, rc);
  if (!refined.ok()) return refined.status();
  const double strength = KnobStrength(cand, refined->x);
  absl::StatusOr<std::string> spec = ModelAtPoint(study.model, &cand, strength, study.knobs, lead.retune);
  if (!spec.ok()) return spec.status();
  int64_t sweep_id = 0;
  absl::StatusOr<v1::JobList> jobs = RunSweep(
      session, ModelsAtRowsYaml(study.rows, {*spec}, "diagnose: the refined fit", c.scale, c.replicates),
      "diagnose", c.quiet, &sweep_id, rc);
  if (!jobs.ok()) return jobs.status();
  const std::string name = lead.name;
  for (CandidateFit& f : d.candidates) {
    if (f.name != name) continue;
    f.strength = strength;
    if (std::isfinite(refined->strength_se)) f.strength_se = refined->strength_se;
  }
  return Reassess(d, study.drows, {{name, MeansAt(study.rows, *spec, *jobs)}});
}

}  // namespace

absl::StatusOr<SignatureStudy> StudySignatures(ServiceSession& session, const LoopCommands& c,
                                               const std::string& what, const PickCandidates& pick,
                                               int* rc) {
  Client& client = session.client();
  SignatureStudy study;
  absl::StatusOr<std::string> spec = FetchModelSpec(client, c.model, what + ": --model", rc);
  if (!spec.ok()) return spec.status();
  study.stored_spec = *spec;
  absl::StatusOr<std::vector<Measurement>> rows =
      FetchSet(client, c.measurements, what + ": --measurements", rc);
  if (!rows.ok()) return rows.status();
  study.measurements = *rows;
  auto failed = [&](const absl::Status& status) {
    *rc = FailWith(what, status);
    return status;
  };
  absl::StatusOr<dem::ModelSpec> model = dem::scenario::ParseModelOrName(study.stored_spec);
  if (!model.ok()) return failed(model.status());
  study.model = *model;
  if (absl::Status p = pick(study.model, &study.candidates, &study.knobs); !p.ok()) return failed(p);
  absl::StatusOr<std::vector<SignatureRow>> all = SignatureRows(*rows, dem::scenario::PaperOre());
  if (!all.ok()) return failed(all.status());
  absl::StatusOr<std::vector<std::vector<std::string>>> models =
      DesignModels(study.model, study.stored_spec, study.candidates, study.knobs);
  if (!models.ok()) return failed(models.status());
  v1::JobList jobs;
  for (const std::string& yaml : SignatureSpecYamls(
           *all, *models, absl::StrFormat("%s %s on %s", what, c.model, c.measurements), c.scale,
           c.replicates, SweepLimits{}.max_jobs)) {
    int64_t sweep_id = 0;
    absl::StatusOr<v1::JobList> part = RunSweep(session, yaml, what, c.quiet, &sweep_id, rc);
    if (!part.ok()) return part.status();
    if (study.sweep_id == 0) study.sweep_id = sweep_id;
    study.last_sweep_id = sweep_id;
    for (const v1::JobRecord& j : part->jobs()) *jobs.add_jobs() = j;
  }
  study.jobs = jobs.jobs_size();
  absl::StatusOr<std::vector<Signature>> signatures =
      CollectSignatures(*all, study.candidates, study.knobs, *models, jobs);
  if (!signatures.ok()) return failed(signatures.status());
  study.signatures = std::move(*signatures);
  absl::StatusOr<std::vector<DiagnosedRow>> drows =
      DiagnosisRows(*rows, *all, c.replicates, &study.signatures, &study.rows);
  if (!drows.ok()) return failed(drows.status());
  study.drows = std::move(*drows);
  return study;
}

absl::StatusOr<DiagnoseResult> DiagnoseInSession(ServiceSession& session, const LoopCommands& c,
                                                 int* rc) {
  const PickCandidates pick = [&](const dem::ModelSpec& model, std::vector<Candidate>* candidates,
                                  std::vector<RetuneKnob>* knobs) {
    absl::StatusOr<std::vector<Candidate>> chosen =
        SelectCandidates(ListCandidates(model), c.only_candidates, c.exclude_candidates);
    if (!chosen.ok()) return chosen.status();
    if (chosen->empty()) {
      return absl::InvalidArgumentError(
          "no candidate is left to weigh (crosscut diagnose lists them without --candidates "
          "and --exclude)");
    }
    *candidates = std::move(*chosen);
    *knobs = RetuneKnobs(model);
    return absl::OkStatus();
  };
  absl::StatusOr<SignatureStudy> study = StudySignatures(session, c, "diagnose", pick, rc);
  if (!study.ok()) return study.status();
  absl::StatusOr<Diagnosis> d = Diagnose(study->drows, study->signatures);
  if (!d.ok()) {
    *rc = FailWith("diagnose", d.status());
    return d.status();
  }
  if (absl::Status v =
          Verify(session, c, *study, LeadingFits(*d, kVerifiedCandidates), "the best fits", *d, rc);
      !v.ok()) {
    if (*rc == 0) *rc = FailWith("diagnose: verifying the best fits", v);
    return v;
  }
  if (absl::Status r = RefineLeader(session, c, *study, *d, rc); !r.ok()) {
    if (*rc == 0) *rc = FailWith("diagnose: refining the best fit", r);
    return r;
  }
  // `unexplained` says that no candidate brings the measurements within noise: it is said
  // only once every candidate has been run, since a quadratic surrogate that misses a row's
  // response can rank the one that explains below the three verified (docs/diagnose.md).
  if (d->verdict == Verdict::kUnexplained && !UnverifiedFits(*d).empty()) {
    const std::string leader = d->candidates.front().name;
    if (absl::Status v = Verify(session, c, *study, UnverifiedFits(*d), "the other fits", *d, rc);
        !v.ok()) {
      if (*rc == 0) *rc = FailWith("diagnose: verifying the other fits", v);
      return v;
    }
    if (d->candidates.front().name != leader) {
      if (absl::Status r = RefineLeader(session, c, *study, *d, rc); !r.ok()) {
        if (*rc == 0) *rc = FailWith("diagnose: refining the best fit", r);
        return r;
      }
    }
  }
  const std::string sweeps = study->last_sweep_id > study->sweep_id
                                 ? fmt::format("sweeps {} to {}", study->sweep_id, study->last_sweep_id)
                                 : fmt::format("sweep {}", study->sweep_id);
  std::cerr << fmt::format("diagnose: signatures in {} of {} ({} jobs)\n", sweeps,
                           session.where(), study->jobs);
  return DiagnoseResult{std::move(*d), study->candidates, study->knobs};
}

int RunDiagnose(const LoopCommands& c) {
  std::unique_ptr<ServiceSession> session = OpenSession(c, "diagnose");
  if (!session) return 1;
  int rc = 0;
  absl::StatusOr<DiagnoseResult> r = DiagnoseInSession(*session, c, &rc);
  if (!r.ok()) return rc != 0 ? rc : 1;
  if (c.format == Format::kJson) {
    PrintDiagnosisJson(c, r->diagnosis, r->candidates, r->knobs);
  } else {
    PrintDiagnosisTable(c, r->diagnosis, r->candidates, r->knobs);
  }
  if (!c.report_path.empty()) {
    if (absl::Status s = WriteDiagnosisReport(c, r->diagnosis, r->candidates); !s.ok()) {
      std::cerr << s.message() << "\n";
      return 1;
    }
    std::cerr << "diagnose: its report: " << c.report_path << "\n";
  }
  return 0;
}

}  // namespace crosscut::loop_detail
