#pragma once
// What the loop commands' files share (loop_commands.cpp, compare_command.cpp).
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/loop/candidates.h"
#include "client/loop/compare.h"
#include "client/loop/diagnosis.h"
#include "client/loop/loop_commands.h"
#include "client/loop/signature.h"
#include "dem/scenarios/measurable.h"

namespace crosscut::loop_detail {

// The session of `c`, or nullptr after saying on stderr why it could not open.
std::unique_ptr<ServiceSession> OpenSession(const LoopCommands& c, const std::string& what);
// A stored set's rows; on failure *rc is the exit code (Fail has said why).
absl::StatusOr<std::vector<dem::scenario::Measurement>> FetchSet(Client& client,
                                                                 const std::string& name,
                                                                 const std::string& what, int* rc);

// A stored model version's full spec; on failure *rc is the exit code (Fail has said why).
absl::StatusOr<std::string> FetchModelSpec(Client& client, const std::string& name,
                                           const std::string& what, int* rc);

int RunCompare(const LoopCommands& c);
struct StoredComparison {
  ComparisonReport report;
  int64_t id = 0, sweep_id = 0;
};
// compare on a session already open, printed in c.format.
int CompareInSession(ServiceSession& session, const LoopCommands& c);
void PrintComparison(ServiceSession& session, const LoopCommands& c, const StoredComparison& stored);
// compare's runs and figures, stored, not printed; on failure *rc is the exit code.
absl::StatusOr<StoredComparison> CompareAndStore(ServiceSession& session, const LoopCommands& c,
                                                 int* rc);
// Each condition row's measurement sd from c.noise (OBSERVABLE=SD,...) and c.noise_default.
absl::StatusOr<std::vector<double>> NoiseSds(const LoopCommands& c,
                                             const std::vector<dem::scenario::Measurement>& rows);
// synth's measurements of the conditions `rows` (c.truth, c.seed, c.repeats, c.scale), each
// with its noise sd; the truth's runs go to `session`'s DB.
absl::StatusOr<std::vector<dem::scenario::Measurement>> SynthesizeInSession(
    ServiceSession& session, const LoopCommands& c,
    const std::vector<dem::scenario::Measurement>& rows, const std::vector<double>& noise_sd,
    int* rc);

// diagnose's figures (verified), not printed.
struct DiagnoseResult {
  Diagnosis diagnosis;
  std::vector<Candidate> candidates;
  std::vector<RetuneKnob> knobs;
};
absl::StatusOr<DiagnoseResult> DiagnoseInSession(ServiceSession& session, const LoopCommands& c,
                                                 int* rc);

// fit's result: the version saved and its stored comparison.
struct FitResult {
  Candidate candidate;
  double strength = 0.0, strength_se = 0.0;
  StoredComparison comparison;
};
absl::StatusOr<FitResult> FitInSession(ServiceSession& session, const LoopCommands& c, int* rc);
int RunHistory(const LoopCommands& c);
int RunSynth(const LoopCommands& c);
int RunDiagnose(const LoopCommands& c);
int RunFit(const LoopCommands& c);
int RunIdentifiability(const LoopCommands& c);

// A failure found here, not by the server: said on stderr as "what: message"; the exit
// code is 2 for bad input, else 1.
int FailWith(const std::string& what, const absl::Status& s);

// Chooses the candidates (and the knobs re-tuned beside them) for a model.
using PickCandidates = std::function<absl::Status(
    const dem::ModelSpec&, std::vector<Candidate>*, std::vector<RetuneKnob>*)>;

// What diagnose and fit share: the model version and the set, and the picked candidates'
// signatures at the set's conditions (one sweep), cut to the rows a diagnosis can weigh.
struct SignatureStudy {
  std::string stored_spec;
  dem::ModelSpec model;
  std::vector<dem::scenario::Measurement> measurements;
  std::vector<Candidate> candidates;
  std::vector<RetuneKnob> knobs;
  std::vector<SignatureRow> rows;
  std::vector<DiagnosedRow> drows;
  std::vector<Signature> signatures;
  int64_t sweep_id = 0, last_sweep_id = 0;  // the signatures' sweeps: first and last
  int jobs = 0;
};
// On failure *rc is the exit code (it has said why).
absl::StatusOr<SignatureStudy> StudySignatures(ServiceSession& session, const LoopCommands& c,
                                               const std::string& what, const PickCandidates& pick,
                                               int* rc);
// A candidate's strength refined by simulation: rounds of three simulated strengths around
// the best so far and the vertex of the parabola through their chi^2, until chi^2 stops
// falling; the re-tuned knobs stay at `retune`. Its SE is where the last parabola rises by 1.
struct Refined {
  double x = 0.0, chi2 = 0.0, strength_se = std::nan("");
};
absl::StatusOr<Refined> RefineStrength(ServiceSession& session, const LoopCommands& c,
                                       const SignatureStudy& study, const Candidate& candidate,
                                       const Diagnosis& d, double start,
                                       const std::vector<double>& retune, int* rc);
const Candidate& FindCandidate(const std::vector<Candidate>& candidates, const std::string& name);
// The measured rows and the unmeasured rows whose noise can be told, and the signatures
// cut to them (`kept`: their SignatureRows).
absl::StatusOr<std::vector<DiagnosedRow>> DiagnosisRows(
    const std::vector<dem::scenario::Measurement>& rows, const std::vector<SignatureRow>& all,
    int replicates, std::vector<Signature>* signatures, std::vector<SignatureRow>* kept);

// Submits the spec, runs it (embedded workers, or the server's) and returns its jobs once
// every one has ended; on failure *rc is the exit code (it has said why).
absl::StatusOr<v1::JobList> RunSweep(ServiceSession& session, const std::string& yaml,
                                     const std::string& what, bool quiet, int64_t* sweep_id,
                                     int* rc);

}  // namespace crosscut::loop_detail
