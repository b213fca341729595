#include "client/analysis/regression.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "absl/strings/str_format.h"
#include "client/analysis/statistics.h"

namespace crosscut::analysis {

std::string Term::Name(const std::vector<std::string>& symbols) const {
  if (factors.empty()) return "1";
  std::string name;
  for (int f : factors) name += (name.empty() ? "" : "*") + symbols[f];
  return name;
}

std::vector<Term> FullInteractionModel(int factors) {
  std::vector<Term> terms = {Term{}};
  // Subsets by size, then in lexicographic order within a size.
  for (int size = 1; size <= factors; ++size) {
    std::vector<int> pick(size);
    for (int k = 0; k < size; ++k) pick[k] = k;
    while (true) {
      terms.push_back(Term{pick});
      int k = size - 1;
      while (k >= 0 && pick[k] == factors - size + k) --k;
      if (k < 0) break;
      ++pick[k];
      for (int j = k + 1; j < size; ++j) pick[j] = pick[j - 1] + 1;
    }
  }
  return terms;
}

absl::StatusOr<std::vector<Term>> ParseModelForm(const std::string& form,
                                                 const std::vector<std::string>& symbols) {
  std::vector<Term> terms;
  bool intercept = true;
  std::string text = form;
  std::replace(text.begin(), text.end(), '+', ' ');
  std::istringstream words(text);
  std::string word;
  while (words >> word) {
    if (word == "-1") {
      intercept = false;
      continue;
    }
    if (word == "1") continue;
    Term term;
    std::istringstream parts(word);
    std::string part;
    while (std::getline(parts, part, '*')) {
      const auto it = std::find(symbols.begin(), symbols.end(), part);
      if (it == symbols.end()) {
        std::string known;
        for (const std::string& s : symbols) known += (known.empty() ? "" : ", ") + s;
        return absl::InvalidArgumentError(
            absl::StrFormat("--model: term '%s' uses '%s', which is no factor symbol (known: %s)",
                            word, part, known));
      }
      term.factors.push_back(static_cast<int>(it - symbols.begin()));
    }
    // A repeated factor is a power (A*A, a response surface's curvature); on a design with
    // two levels of it the fit finds it aliased with the intercept and says so.
    std::sort(term.factors.begin(), term.factors.end());
    terms.push_back(term);
  }
  if (intercept) terms.insert(terms.begin(), Term{});
  if (terms.empty()) return absl::InvalidArgumentError("--model: the form has no terms");
  return terms;
}

double Fit::Predict(const std::vector<Term>& terms, const std::vector<double>& x) const {
  double y = 0.0;
  for (size_t t = 0; t < terms.size(); ++t) {
    double v = coefficients[t].value;
    for (int f : terms[t].factors) v *= x[f];
    y += v;
  }
  return y;
}

absl::StatusOr<Fit> FitLeastSquares(const std::vector<std::vector<double>>& points,
                                    const std::vector<double>& y, const std::vector<Term>& terms,
                                    const std::vector<std::string>& symbols) {
  if (points.size() != y.size()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("fit: %d design points but %d responses", points.size(), y.size()));
  }
  Fit fit;
  std::vector<int> rows;
  for (size_t i = 0; i < y.size(); ++i) {
    if (std::isfinite(y[i])) rows.push_back(static_cast<int>(i));
  }
  if (rows.size() < y.size()) {
    fit.warnings.push_back(absl::StrFormat("%d of %d runs gave no value and were left out",
                                           y.size() - rows.size(), y.size()));
  }
  const int n = static_cast<int>(rows.size());
  const int p = static_cast<int>(terms.size());
  if (n < p) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "fit: %d usable runs cannot estimate %d terms; the design is too small for the model", n,
        p));
  }
  Eigen::MatrixXd X(n, p);
  Eigen::VectorXd Y(n);
  for (int r = 0; r < n; ++r) {
    const std::vector<double>& x = points[rows[r]];
    for (int t = 0; t < p; ++t) {
      double v = 1.0;
      for (int f : terms[t].factors) v *= x[f];
      X(r, t) = v;
    }
    Y(r) = y[rows[r]];
  }
  // Which terms the design can estimate: a term whose column is (numerically) a
  // combination of earlier ones is aliased. Columns are scaled to unit norm first, so the
  // test does not depend on the factors' units.
  Eigen::VectorXd scale = X.colwise().norm().transpose();
  for (int t = 0; t < p; ++t) {
    if (scale(t) == 0.0) scale(t) = 1.0;
  }
  const Eigen::MatrixXd Xs = X * scale.cwiseInverse().asDiagonal();
  std::vector<int> kept;
  for (int t = 0; t < p; ++t) {
    std::vector<int> trial = kept;
    trial.push_back(t);
    Eigen::MatrixXd sub(n, trial.size());
    for (size_t k = 0; k < trial.size(); ++k) sub.col(k) = Xs.col(trial[k]);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(sub);
    qr.setThreshold(1e-10);
    if (qr.rank() == static_cast<int>(trial.size())) {
      kept.push_back(t);
    } else {
      fit.warnings.push_back(absl::StrFormat(
          "term %s cannot be estimated from this design (aliased with earlier terms); set to 0",
          terms[t].Name(symbols)));
    }
  }
  const int q = static_cast<int>(kept.size());
  Eigen::MatrixXd Xk(n, q);
  for (int k = 0; k < q; ++k) Xk.col(k) = X.col(kept[k]);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Xk);
  const Eigen::VectorXd beta = qr.solve(Y);
  const Eigen::VectorXd residual = Y - Xk * beta;
  fit.observations = n;
  fit.parameters = q;
  fit.residual_dof = n - q;
  fit.residual_ss = residual.squaredNorm();
  const double mean = Y.mean();
  const double total_ss = (Y.array() - mean).square().sum();
  const bool has_intercept =
      std::any_of(kept.begin(), kept.end(), [&](int t) { return terms[t].factors.empty(); });
  const double reference_ss = has_intercept ? total_ss : Y.squaredNorm();
  fit.r_squared = reference_ss > 0 ? 1.0 - fit.residual_ss / reference_ss : 1.0;
  const int model_dof = has_intercept ? q - 1 : q;
  const int total_dof = has_intercept ? n - 1 : n;
  fit.adjusted_r_squared =
      fit.residual_dof > 0 && total_dof > 0 && reference_ss > 0
          ? 1.0 - (fit.residual_ss / fit.residual_dof) / (reference_ss / total_dof)
          : std::nan("");
  (void)model_dof;
  fit.residual_sd =
      fit.residual_dof > 0 ? std::sqrt(fit.residual_ss / fit.residual_dof) : std::nan("");
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Constant(q, q, std::nan(""));
  if (fit.residual_dof > 0) {
    const Eigen::MatrixXd xtx_inverse = (Xk.transpose() * Xk).inverse();
    covariance = xtx_inverse * (fit.residual_ss / fit.residual_dof);
  } else {
    fit.warnings.push_back(
        "no residual degrees of freedom: the model is saturated; no standard errors");
  }
  fit.coefficients.resize(p);
  for (int t = 0; t < p; ++t) {
    fit.coefficients[t].term = terms[t].Name(symbols);
    fit.coefficients[t].estimable = false;
    fit.coefficients[t].standard_error = std::nan("");
    fit.coefficients[t].t = std::nan("");
    fit.coefficients[t].p = std::nan("");
  }
  for (int k = 0; k < q; ++k) {
    Coefficient& c = fit.coefficients[kept[k]];
    c.estimable = true;
    c.value = beta(k);
    c.standard_error = std::sqrt(covariance(k, k));
    c.t = c.value / c.standard_error;
    c.p = fit.residual_dof > 0 ? StudentTwoSidedP(c.t, fit.residual_dof) : std::nan("");
  }
  // Pure error: the spread of replicates at the same design point.
  std::map<std::vector<double>, std::vector<double>> groups;
  for (int r = 0; r < n; ++r) groups[points[rows[r]]].push_back(Y(r));
  fit.distinct_points = static_cast<int>(groups.size());
  for (const auto& [x, values] : groups) {
    double m = 0;
    for (double v : values) m += v / values.size();
    for (double v : values) fit.pure_error_ss += (v - m) * (v - m);
  }
  fit.pure_error_dof = n - fit.distinct_points;
  fit.lack_of_fit_dof = fit.distinct_points - q;
  fit.lack_of_fit_ss = std::max(0.0, fit.residual_ss - fit.pure_error_ss);
  if (fit.pure_error_dof > 0 && fit.lack_of_fit_dof > 0 && fit.pure_error_ss > 0) {
    fit.lack_of_fit_f =
        (fit.lack_of_fit_ss / fit.lack_of_fit_dof) / (fit.pure_error_ss / fit.pure_error_dof);
    fit.lack_of_fit_p = FisherUpperP(fit.lack_of_fit_f, fit.lack_of_fit_dof, fit.pure_error_dof);
  } else {
    fit.lack_of_fit_f = std::nan("");
    fit.lack_of_fit_p = std::nan("");
    if (fit.lack_of_fit_dof == 0) {
      fit.warnings.push_back(
          "as many terms as distinct design points: lack of fit cannot be tested "
          "(add centre points or a level)");
    }
  }
  return fit;
}

}  // namespace crosscut::analysis
