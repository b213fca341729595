#pragma once
// Distribution tails for the regression's and the diagnosis's tests: Student t and Fisher F,
// through the regularized incomplete beta function (continued fraction, modified Lentz),
// and chi^2, through the regularized incomplete gamma function (series and continued
// fraction, Numerical Recipes' split at x = a + 1).
namespace crosscut::analysis {

// I_x(a, b) for a, b > 0 and x in [0, 1].
double RegularizedIncompleteBeta(double a, double b, double x);
// P(|T| > |t|) for Student t with `dof` degrees of freedom.
double StudentTwoSidedP(double t, double dof);
// P(F > f) for Fisher F with (d1, d2) degrees of freedom.
double FisherUpperP(double f, double d1, double d2);

// Q(a, x) = Gamma(a, x) / Gamma(a), the upper regularized incomplete gamma, a > 0, x >= 0.
double RegularizedUpperGamma(double a, double x);
// P(X > x) for chi^2 with `dof` degrees of freedom.
double ChiSquaredUpperP(double x, double dof);
// The x with P(X <= x) = p for chi^2 with `dof` degrees of freedom, 0 < p < 1 (bisection).
double ChiSquaredQuantile(double p, double dof);

}  // namespace crosscut::analysis
