// Measurement sets as a lab writes them: every kind of bad row is refused with its file,
// line and field, and nothing of a refused set reaches the database.
#include "client/loop/measurement_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "db/results_db.h"
#include "server/convert_loop.h"

namespace crosscut {
namespace {

const std::string kHeader = "scenario,condition,observable,value,sd,repeats,unit,source\n";
const std::string kGood = "lifting_cylinder,,repose_angle_deg,29,1.91,3,deg,Table 3\n";

std::string Refusal(const std::string& bad_row) {
  absl::StatusOr<std::vector<dem::scenario::Measurement>> rows =
      ParseMeasurements(kHeader + kGood + bad_row, "lab.csv");
  EXPECT_FALSE(rows.ok()) << bad_row;
  return rows.ok() ? "" : std::string(rows.status().message());
}

TEST(MeasurementFile, ReadsAPaperRowWithItsUncertaintyOfTheMean) {
  absl::StatusOr<std::vector<dem::scenario::Measurement>> rows =
      ParseMeasurements(kHeader + kGood + "cutter,aperture_mm=15,cutter.extraction_15mm_pct,42.9,0.029,1,%,s\n",
                        "lab.csv");
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_EQ((*rows)[0].line, 2);
  EXPECT_NEAR((*rows)[0].uncertainty(), 1.91 / std::sqrt(3.0), 1e-15);
  EXPECT_EQ((*rows)[1].observable, "extraction_15mm_pct");  // the scenario prefix dropped
  EXPECT_EQ((*rows)[1].condition.at("aperture_mm"), 15.0);
}

TEST(MeasurementFile, RefusesAnUnknownScenarioParameterOrObservableWithDidYouMean) {
  EXPECT_EQ(Refusal("lifting_cylindre,,repose_angle_deg,29,1,1,deg,s\n"),
            "lab.csv:3: scenario=lifting_cylindre must be one of cutter, lifting_cylinder, "
            "shear_box, draw_down, sphere_drop, sphere_roll, sphere_pair; did you mean 'lifting_cylinder'?");
  const std::string parameter = Refusal("cutter,aperture=15,extraction_15mm_pct,42.9,1,1,%,s\n");
  EXPECT_EQ(parameter.rfind("lab.csv:3: condition=aperture=15: ", 0), 0u) << parameter;
  EXPECT_NE(parameter.find("did you mean 'aperture_mm'"), std::string::npos) << parameter;
  const std::string observable = Refusal("lifting_cylinder,,repose_angel_deg,29,1,1,deg,s\n");
  EXPECT_EQ(observable.rfind("lab.csv:3: observable=repose_angel_deg must be one of "
                             "lifting_cylinder's: ", 0),
            0u)
      << observable;
  EXPECT_NE(observable.find("did you mean 'repose_angle_deg'?"), std::string::npos) << observable;
}

TEST(MeasurementFile, RefusesAParameterOutOfRange) {
  const std::string message = Refusal("cutter,aperture_mm=-5,extraction_15mm_pct,42.9,1,1,%,s\n");
  EXPECT_EQ(message.rfind("lab.csv:3: condition=aperture_mm=-5: ", 0), 0u) << message;
  EXPECT_NE(message.find("aperture_mm=-5 must be"), std::string::npos) << message;
}

TEST(MeasurementFile, RefusesAMissingZeroOrNegativeSd) {
  EXPECT_EQ(Refusal("shear_box,,internal_friction_angle_deg,59,,3,deg,s\n"),
            "lab.csv:3: sd: missing; every measured value needs its standard deviation");
  EXPECT_EQ(Refusal("shear_box,,internal_friction_angle_deg,59,0,3,deg,s\n"),
            "lab.csv:3: sd=0 must be a number > 0 (a measurement without its uncertainty cannot "
            "be weighed)");
  EXPECT_EQ(Refusal("shear_box,,internal_friction_angle_deg,59,-2,3,deg,s\n"),
            "lab.csv:3: sd=-2 must be a number > 0 (a measurement without its uncertainty cannot "
            "be weighed)");
}

TEST(MeasurementFile, RefusesAUnitThatIsNotTheObservables) {
  EXPECT_EQ(Refusal("lifting_cylinder,,bulk_density_kg_m3,1.7,0.1,1,g/cm3,s\n"),
            "lab.csv:3: unit=g/cm3 must be kg/m3, the unit of lifting_cylinder.bulk_density_kg_m3");
}

TEST(MeasurementFile, RefusesTheSameConditionAndObservableTwiceNamingTheFirstLine) {
  EXPECT_EQ(Refusal("lifting_cylinder,,lifting_cylinder.repose_angle_deg,30,1,1,deg,s\n"),
            "lab.csv:3: observable=repose_angle_deg must be measured once per condition: line 2 "
            "has lifting_cylinder.repose_angle_deg at condition '' already");
}

// The server checks a set again (any client may send one) and the database takes it
// whole or not at all.
class MeasurementImport : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("crosscut_import_" + std::to_string(::getpid()) + ".db"))
                .string();
    std::filesystem::remove(path_);
    db_ = *db::ResultsDb::Open(path_);
  }
  void TearDown() override {
    db_.reset();
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
  }
  v1::MeasurementSet Set(const std::vector<dem::scenario::Measurement>& rows) {
    v1::MeasurementSet set;
    set.set_name("lab");
    set.set_source_file("lab.csv");
    for (const auto& m : rows) *set.add_rows() = ToMeasurementProto(m);
    return set;
  }
  std::string path_;
  std::unique_ptr<db::ResultsDb> db_;
};

TEST_F(MeasurementImport, ARefusedRowLeavesTheDatabaseWithoutTheSet) {
  auto rows = *ParseMeasurements(kHeader + kGood, "lab.csv");
  dem::scenario::Measurement bad = rows[0];
  bad.observable = "internal_friction_angle_deg";
  bad.sd = -1;
  bad.line = 9;
  rows.push_back(bad);
  absl::StatusOr<db::MeasurementSet> checked = ToMeasurementSetRow(Set(rows));
  ASSERT_FALSE(checked.ok());
  EXPECT_EQ(checked.status().message().rfind("lab.csv:9: observable=internal_friction_angle_deg", 0), 0u)
      << checked.status();
  // A duplicate only the database sees (two rows the client did not compare): rolled back.
  rows.pop_back();
  rows.push_back(rows[0]);
  rows.back().line = 4;
  absl::StatusOr<db::MeasurementSet> twice = ToMeasurementSetRow(Set(rows));
  ASSERT_TRUE(twice.ok()) << twice.status();
  const absl::Status stored = db_->ImportMeasurements(*twice);
  EXPECT_EQ(stored.message(),
            "lab.csv:4: observable=repose_angle_deg must be measured once per condition: line 2 "
            "has repose_angle_deg at condition '' already");
  EXPECT_TRUE(db_->ListMeasurementSets()->empty());
  EXPECT_TRUE(absl::IsNotFound(db_->GetMeasurementSet("lab").status()));
}

TEST_F(MeasurementImport, ASetIsStoredWholeOnceAndReadsBackToTheSameCsv) {
  const std::string text = kHeader + kGood +
                           "cutter,aperture_mm=15,extraction_15mm_pct,42.9,0.029,1,%,\"Figure 6, 1D\"\n";
  auto rows = *ParseMeasurements(text, "lab.csv");
  ASSERT_TRUE(db_->ImportMeasurements(*ToMeasurementSetRow(Set(rows))).ok());
  EXPECT_TRUE(absl::IsAlreadyExists(db_->ImportMeasurements(*ToMeasurementSetRow(Set(rows)))));
  v1::MeasurementSet back;
  ToMeasurementSetProto(*db_->GetMeasurementSet("lab"), true, &back);
  std::vector<dem::scenario::Measurement> read;
  for (const auto& m : back.rows()) read.push_back(FromMeasurementProto(m));
  EXPECT_EQ(MeasurementCsv(read), text);
}

}  // namespace
}  // namespace crosscut

namespace crosscut {
namespace {

TEST(ShippedData, EveryMeasurementSetAndConditionsFileReadsAndCitesItsSource) {
  int sets = 0, conditions = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(CROSSCUT_SOURCE_DIR "/data/measurements")) {
    absl::StatusOr<std::vector<dem::scenario::Measurement>> rows =
        ReadMeasurementFile(entry.path().string());
    ASSERT_TRUE(rows.ok()) << rows.status();
    for (const auto& m : *rows) EXPECT_FALSE(m.source.empty()) << entry.path() << ":" << m.line;
    ++sets;
  }
  for (const auto& entry :
       std::filesystem::directory_iterator(CROSSCUT_SOURCE_DIR "/data/conditions")) {
    absl::StatusOr<std::vector<dem::scenario::Measurement>> rows =
        ReadConditionsFile(entry.path().string());
    ASSERT_TRUE(rows.ok()) << rows.status();
    ++conditions;
  }
  EXPECT_GE(sets, 2);
  EXPECT_GE(conditions, 3);
}

}  // namespace
}  // namespace crosscut

namespace crosscut {
namespace {

std::string WriteConditions(const std::string& name, const std::string& rows) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << "scenario,condition,observable,source\n" << rows;
  return path;
}

TEST(ConditionsFiles, SeveralAreReadAsOneSetInTheOrderGivenEachRowKeepingItsFileAndLine) {
  const std::string spheres = WriteConditions(
      "spheres-part.csv", "sphere_drop,diameter_mm=10 drop_height_m=0.02,rebound_ratio,short\n");
  const std::string lab = WriteConditions(
      "lab-part.csv",
      "lifting_cylinder,,repose_angle_deg,heap\nlifting_cylinder,,bulk_density_kg_m3,fill\n");
  absl::StatusOr<std::vector<dem::scenario::Measurement>> rows =
      ReadConditionsFiles({spheres, lab});
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_EQ(rows->size(), 3u);
  EXPECT_EQ((*rows)[0].observable, "rebound_ratio");
  EXPECT_EQ((*rows)[0].file, spheres);
  EXPECT_EQ((*rows)[0].line, 2);
  EXPECT_EQ((*rows)[2].observable, "bulk_density_kg_m3");
  EXPECT_EQ((*rows)[2].file, lab);
  EXPECT_EQ((*rows)[2].line, 3);
}

TEST(ConditionsFiles, AConditionNamedInTwoOfThemIsRefusedWithBothFilesAndLines) {
  const std::string a = WriteConditions("a.csv", "lifting_cylinder,,repose_angle_deg,heap\n");
  const std::string b = WriteConditions(
      "b.csv",
      "lifting_cylinder,,bulk_density_kg_m3,fill\nlifting_cylinder,,repose_angle_deg,again\n");
  absl::StatusOr<std::vector<dem::scenario::Measurement>> rows = ReadConditionsFiles({a, b});
  ASSERT_FALSE(rows.ok());
  EXPECT_EQ(rows.status().message(),
            b +
                ":3: observable=repose_angle_deg must be named once per condition over all the "
                "conditions files: " +
                a +
                ":2 has lifting_cylinder.repose_angle_deg at condition "
                "'' already");
}

TEST(ConditionsFiles, ABadRowInTheSecondFileIsRefusedWithThatFileAndLine) {
  const std::string a = WriteConditions("good.csv", "lifting_cylinder,,repose_angle_deg,heap\n");
  const std::string b = WriteConditions("bad.csv", "lifting_cylinder,,repose_angel_deg,typo\n");
  absl::StatusOr<std::vector<dem::scenario::Measurement>> rows = ReadConditionsFiles({a, b});
  ASSERT_FALSE(rows.ok());
  EXPECT_NE(rows.status().message().find("bad.csv"), std::string::npos) << rows.status();
  EXPECT_NE(rows.status().message().find("repose_angel_deg"), std::string::npos) << rows.status();
}

}  // namespace
}  // namespace crosscut
