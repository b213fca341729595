#pragma once
// What the loop commands' files share (loop_commands.cpp, compare_command.cpp).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/loop/candidates.h"
#include "client/loop/diagnosis.h"
#include "client/loop/loop_commands.h"
#include "client/loop/signature.h"
#include "dem/scenarios/measurable.h"

namespace crosscut::loop_detail {

// The session of `c`, or nullptr after saying on stderr why it could not open.
std::unique_ptr<ServiceSession> OpenSession(const LoopCommands& c, const std::string& what);
// Written beside `path` and renamed into place: whole or not at all.
absl::Status WriteWhole(const std::string& path, const std::string& text);
// A stored set's rows; on failure *rc is the exit code (Fail has said why).
absl::StatusOr<std::vector<dem::scenario::Measurement>> FetchSet(Client& client,
                                                                 const std::string& name,
                                                                 const std::string& what, int* rc);

int RunCompare(const LoopCommands& c);
// compare on a session already open (fit compares the version it saved).
int CompareInSession(ServiceSession& session, const LoopCommands& c);
int RunHistory(const LoopCommands& c);
int RunSynth(const LoopCommands& c);
int RunDiagnose(const LoopCommands& c);
int RunFit(const LoopCommands& c);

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
  int64_t sweep_id = 0;
  int jobs = 0;
};
// On failure *rc is the exit code (it has said why).
absl::StatusOr<SignatureStudy> StudySignatures(ServiceSession& session, const LoopCommands& c,
                                               const std::string& what, const PickCandidates& pick,
                                               int* rc);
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
