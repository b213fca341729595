// The SE beside each extraction of a sweep's table: the replicates' sd / sqrt(n), none for
// a level of one run.
#include "client/extraction_se.h"

#include <gtest/gtest.h>

#include <cmath>

namespace crosscut {
namespace {

TEST(ExtractionSe, IsTheReplicatesSdOverRootNAndNoneForASingleRun) {
  v1::ExtractionTable t;
  for (auto [level, sd, n] : {std::tuple{"60", 8.0, int64_t{4}}, std::tuple{"15", 0.0, int64_t{1}},
                              std::tuple{"30", std::nan(""), int64_t{3}}}) {
    v1::ExtractionCell* c = t.add_cells();
    c->set_parameter("aperture_mm");
    c->set_level(level);
    c->set_diameter_mm(2.5);
    c->set_mean_pct(95.0);
    c->set_sd_pct(sd);
    c->set_n(n);
  }
  const std::vector<double> se = ExtractionStandardErrors(t);
  ASSERT_EQ(se.size(), 3u);
  EXPECT_DOUBLE_EQ(se[0], 4.0);
  EXPECT_TRUE(std::isnan(se[1]));  // one run: its spread is unknown
  EXPECT_TRUE(std::isnan(se[2]));  // no sd (replicates without a value)
}

}  // namespace
}  // namespace crosscut
