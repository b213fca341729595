#pragma once
// Rocky's stiffness convention, shared by the normal laws that offer it: each body is a
// spring K = E L (L its diameter; a wall uses the contacting particle's diameter and the
// wall's E), and a pair combines its two springs in series.
namespace dem {

inline double SeriesBodyStiffness(double youngs_i, double radius_i, double youngs_j,
                                  double radius_j) {
  const double k_i = youngs_i * 2.0 * radius_i;
  const double k_j = youngs_j * 2.0 * radius_j;
  return k_i * k_j / (k_i + k_j);
}

}  // namespace dem
