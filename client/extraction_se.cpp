#include "client/extraction_se.h"

#include <cmath>

namespace crosscut {

std::vector<double> ExtractionStandardErrors(const v1::ExtractionTable& table) {
  std::vector<double> out;
  out.reserve(table.cells_size());
  for (const v1::ExtractionCell& c : table.cells()) {
    out.push_back(c.n() > 1 && std::isfinite(c.sd_pct())
                      ? c.sd_pct() / std::sqrt(static_cast<double>(c.n()))
                      : std::nan(""));
  }
  return out;
}

}  // namespace crosscut
