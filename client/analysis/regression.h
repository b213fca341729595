#pragma once
// Least squares of a polynomial model form in natural units, as the paper fitted its
// Eqs. 2-5: coefficients with standard errors and t tests, R^2 and adjusted R^2, and,
// from replicated design points, pure error and lack of fit.
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace crosscut::analysis {

// A product of factors (indices into the factor list); no factors = the intercept.
struct Term {
  std::vector<int> factors;
  std::string Name(const std::vector<std::string>& symbols) const;  // "1", "A", "A*B"
};

// The intercept, the main effects and every interaction, in the paper's order:
// 1, A, B, C, A*B, A*C, B*C, A*B*C.
std::vector<Term> FullInteractionModel(int factors);
// A form such as "A + B + C + A*B" or "A + A*A" over the given symbols (the intercept is
// implicit; "-1" drops it). Unknown symbols are refused by name.
absl::StatusOr<std::vector<Term>> ParseModelForm(const std::string& form,
                                                 const std::vector<std::string>& symbols);

struct Coefficient {
  std::string term;
  double value = 0, standard_error = 0, t = 0, p = 0;
  bool estimable = true;  // false: aliased with earlier terms in this design; value 0
};

struct Fit {
  std::vector<Coefficient> coefficients;
  int observations = 0, parameters = 0, residual_dof = 0;
  double r_squared = 0, adjusted_r_squared = 0, residual_sd = 0, residual_ss = 0;
  // Replicated points split the residual into pure error and lack of fit.
  int distinct_points = 0, pure_error_dof = 0, lack_of_fit_dof = 0;
  double pure_error_ss = 0, lack_of_fit_ss = 0, lack_of_fit_f = 0, lack_of_fit_p = 0;
  std::vector<std::string> warnings;
  double Predict(const std::vector<Term>& terms, const std::vector<double>& x) const;
};

// `points` are the factor settings (natural units), `y` the responses; NaN responses are
// left out with a warning. Refused when there are fewer usable observations than terms.
absl::StatusOr<Fit> FitLeastSquares(const std::vector<std::vector<double>>& points,
                                    const std::vector<double>& y, const std::vector<Term>& terms,
                                    const std::vector<std::string>& symbols);

}  // namespace crosscut::analysis
