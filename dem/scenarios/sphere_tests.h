#pragma once
// The sphere tests: a sphere dropped on a plate, a sphere rolling on it, and two spheres
// colliding. Milliseconds a run; each isolates what the lab tests mix (restitution and
// drag; rolling resistance; a wall's and a pair's adhesion), which is what lets diagnose
// tell effects apart (docs/diagnose.md). Their rows are in catalog.cpp's table.
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/scenarios/catalog.h"

namespace dem::scenario {

std::vector<ScenarioParameter> SphereDropParameters(const std::string& scenario);
std::vector<std::string> SphereDropObservables(const std::string& scenario);
absl::Status CheckSphereDrop(const ScenarioRun& run);
absl::StatusOr<ScenarioOutcome> RunSphereDrop(const ScenarioRun& run,
                                              const std::function<void(double)>& progress);

std::vector<ScenarioParameter> SphereRollParameters(const std::string& scenario);
std::vector<std::string> SphereRollObservables(const std::string& scenario);
absl::Status CheckSphereRoll(const ScenarioRun& run);
absl::StatusOr<ScenarioOutcome> RunSphereRoll(const ScenarioRun& run,
                                              const std::function<void(double)>& progress);

std::vector<ScenarioParameter> SpherePairParameters(const std::string& scenario);
std::vector<std::string> SpherePairObservables(const std::string& scenario);
absl::Status CheckSpherePair(const ScenarioRun& run);
absl::StatusOr<ScenarioOutcome> RunSpherePair(const ScenarioRun& run,
                                              const std::function<void(double)>& progress);

}  // namespace dem::scenario
