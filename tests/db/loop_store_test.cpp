// Model versions and comparisons in the results database: a version is saved once with
// a parent that exists, and v_comparisons lists chi^2/dof oldest model first.
#include <gtest/gtest.h>

#include <filesystem>

#include "db/results_db.h"

namespace crosscut::db {
namespace {

class LoopStore : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("crosscut_loop_store_" + std::to_string(::getpid()) + ".db"))
                .string();
    std::filesystem::remove(path_);
    db_ = *ResultsDb::Open(path_);
    ASSERT_TRUE(db_->ImportMeasurements({"lab", "lab.csv", "", {{2, "shear_box", "", "a_deg", 59, 2, 3, "deg", "T3"}}}).ok());
  }
  void TearDown() override {
    db_.reset();
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
  }
  Comparison Of(const std::string& model, double chi2, int64_t dof) {
    Comparison c;
    c.model = model;
    c.measurement_set = "lab";
    c.scale = "smoke";
    c.kernel_version = "k";
    c.replicates = 3;
    c.chi2 = chi2;
    c.dof = dof;
    c.rows = {{"shear_box", "", "a_deg", 59, 2.08, 3, 1.2, 52.2, 0.5, -5.2, 3}};
    return c;
  }
  std::string path_;
  std::unique_ptr<ResultsDb> db_;
};

TEST_F(LoopStore, AVersionIsSavedOnceAndOnlyWithAParentThatExists) {
  ASSERT_TRUE(db_->SaveModelVersion({"base", "normal=x", std::nullopt, "first", ""}).ok());
  EXPECT_TRUE(absl::IsAlreadyExists(db_->SaveModelVersion({"base", "normal=y", std::nullopt, "", ""})));
  EXPECT_TRUE(absl::IsNotFound(db_->SaveModelVersion({"next", "normal=y", "nobody", "", ""})));
  ASSERT_TRUE(db_->SaveModelVersion({"next", "normal=y", "base", "adds y", ""}).ok());
  const std::vector<ModelVersion> all = *db_->ListModelVersions();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].parent.value_or(""), "base");
  EXPECT_EQ(db_->GetModelVersion("base")->spec, "normal=x");
  EXPECT_FALSE(db_->GetModelVersion("base")->created_at.empty());
}

TEST_F(LoopStore, HistoryListsChi2PerDofOldestModelFirstAndARecordedComparisonReadsBack) {
  ASSERT_TRUE(db_->SaveModelVersion({"base", "normal=x", std::nullopt, "", ""}).ok());
  ASSERT_TRUE(db_->SaveModelVersion({"next", "normal=y", "base", "", ""}).ok());
  const int64_t later = *db_->RecordComparison(Of("next", 4.0, 4));
  const int64_t first = *db_->RecordComparison(Of("base", 40.0, 4));
  // A comparison must name a stored model and set.
  EXPECT_TRUE(absl::IsNotFound(db_->RecordComparison(Of("ghost", 1.0, 1)).status()));
  const std::vector<ComparisonSummary> history = *db_->ListComparisons("");
  ASSERT_EQ(history.size(), 2u);
  EXPECT_EQ(history[0].model, "base");
  EXPECT_EQ(history[0].id, first);
  EXPECT_EQ(history[1].parent.value_or(""), "base");
  EXPECT_TRUE(db_->ListComparisons("other")->empty());
  const Comparison back = *db_->GetComparison(later);
  ASSERT_EQ(back.rows.size(), 1u);
  EXPECT_EQ(back.rows[0].z.value_or(0), -5.2);
  EXPECT_EQ(back.rows[0].n, 3);
  EXPECT_EQ(back.rows[0].repeats, 3);
  EXPECT_EQ(back.rows[0].u, 1.2);
}

}  // namespace
}  // namespace crosscut::db
