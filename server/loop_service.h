#pragma once
// The Loop service: measurement sets, model versions and comparisons in the results
// database, for `crosscut measurements`, `model`, `compare`, `synth` and `history`.
// Thin handlers: the checks and translations are in server/convert_loop.cpp.
#include <memory>
#include <string>

#include "crosscut.grpc.pb.h"
#include "db/results_db.h"

namespace crosscut {

std::unique_ptr<v1::Loop::Service> MakeLoopService(db::ResultsDb& db, std::string token);

// The paper's Solution 2 (Table 6) as model version `paper`, saved on first start.
absl::Status EnsurePaperModelVersion(db::ResultsDb& db);

}  // namespace crosscut
