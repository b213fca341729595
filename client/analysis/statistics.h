#pragma once
// Distribution tails for the regression's tests: Student t and Fisher F, through the
// regularized incomplete beta function (continued fraction, modified Lentz).
namespace crosscut::analysis {

// I_x(a, b) for a, b > 0 and x in [0, 1].
double RegularizedIncompleteBeta(double a, double b, double x);
// P(|T| > |t|) for Student t with `dof` degrees of freedom.
double StudentTwoSidedP(double t, double dof);
// P(F > f) for Fisher F with (d1, d2) degrees of freedom.
double FisherUpperP(double f, double d1, double d2);

}  // namespace crosscut::analysis
