#pragma once
// The calibration's report page (docs/report.md): each fitted response against each factor
// through the best solution, with its goal; the composite desirability the same way; the
// solutions. Pure: the equations and the solutions in, a page out.
#include <string>
#include <vector>

#include "client/analysis/desirability.h"
#include "client/analysis/equations.h"

namespace crosscut::report {

std::string CalibrationHtml(const analysis::CalibrationProblem& problem,
                            const std::vector<analysis::Solution>& solutions,
                            const std::string& equations_source, const std::string& generated_at);

}  // namespace crosscut::report
