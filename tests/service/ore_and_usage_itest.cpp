// The command line as a new user meets it, with real processes: one exit code for bad
// usage everywhere, a did-you-mean for a misspelt flag, checked seeds and shortcuts, named
// models; and a user's own ore file through `sim cutter` and through a sweep on a server,
// a worker and the client's tables.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "tests/service/service_fixture.h"

namespace crosscut::testing {
namespace {

constexpr int kUsage = 2;  // client/cli_parse.h: kExitUsage

class UsageTest : public ServiceTest {
 protected:
  // Runs `crosscut ARGS`, expects `code`, returns what it wrote to stderr.
  std::string Refused(const std::vector<std::string>& args, int code = kUsage) {
    Client(args, code);
    return ReadAll(Path("client.log"));
  }
};

TEST_F(UsageTest, AMisspeltFlagExitsTwoWithADidYouMeanInEveryProgram) {
  std::string err = Refused({"sim", "cutter", "--aperture-mm", "30"});
  EXPECT_NE(err.find("did you mean '--aperture'?"), std::string::npos) << err;
  err = Refused({"sim", "cuter"});
  EXPECT_NE(err.find("did you mean 'cutter'?"), std::string::npos) << err;
  for (const char* binary : {CROSSCUT_SERVER_BIN, CROSSCUT_WORKER_BIN}) {
    const int code =
        RunCommand(binary, {"--lisen", "127.0.0.1:1", "--sever", "x"}, Path("o"), Path("e"));
    EXPECT_EQ(code, kUsage) << binary;
    EXPECT_NE(ReadAll(Path("e")).find("did you mean"), std::string::npos) << ReadAll(Path("e"));
  }
  // A value CLI11 itself refuses (not a number) is bad usage too, not CLI11's 105.
  err = Refused({"sim", "cutter", "--aperture", "wide"});
  EXPECT_NE(err.find("--aperture"), std::string::npos) << err;
}

TEST_F(UsageTest, ANegativeSeedIsRefusedNotWrappedToTwoToTheSixtyFour) {
  for (const char* scenario : {"cutter", "lifting_cylinder"}) {
    const std::string err = Refused({"sim", scenario, "--seed", "-1"});
    EXPECT_NE(err.find("--seed"), std::string::npos) << err;
  }
  const std::string err = Refused({"sim", "cutter", "--seed", "0"});
  EXPECT_NE(err.find("--seed"), std::string::npos) << err;
}

TEST_F(UsageTest, MinusOneIsAShortcutValueAndIsRefused) {
  for (const char* flag : {"--rolling", "--sliding", "--adhesion"}) {
    const std::string err = Refused({"sim", "cutter", "--scale", "smoke", flag, "-1"});
    EXPECT_NE(err.find("=-1 must be in"), std::string::npos) << flag << ": " << err;
  }
}

TEST_F(UsageTest, NamedModelsAreAccepted) {
  const std::string spec = Client({"model", "paper"});
  EXPECT_NE(spec.find("rolling_epsd(mu_r=0.69,"), std::string::npos) << spec;
  EXPECT_NE(Client({"model", "paper", "--given"}).find("rolling_epsd(mu_r=0.69)"),
            std::string::npos);
  EXPECT_NE(Client({"model", "paper-solution-1"}).find("mu_r=0.89"), std::string::npos);
  const std::string err = Refused({"model", "papr"});
  EXPECT_NE(err.find("did you mean 'paper'?"), std::string::npos) << err;
  // A bad spec says "model:" once.
  const std::string bad = Refused({"sim", "cutter", "--model", "normal=foo"});
  EXPECT_EQ(bad.find("model: model:"), std::string::npos) << bad;
  EXPECT_NE(bad.find("model: "), std::string::npos) << bad;
}

TEST_F(UsageTest, ABadOreFileIsRefusedByFileAndLine) {
  const std::string file = WriteSpec("bad-ore.yaml",
                                     "name: bad\ndensity_kg_m3: 2700\ngroups:\n"
                                     "  - {diameter_mm: 12, mass_fraction: 0.5, grade: 1}\n"
                                     "  - {diameter_mm: 6, mass_fraction: 0.5, grade: -3}\n");
  const std::string err = Refused({"sim", "cutter", "--scale", "smoke", "--ore", file});
  EXPECT_NE(err.find(file + ":5: groups[1].grade=-3 must be in [0, 1e6]"), std::string::npos)
      << err;
}

// The numbers after `"key": ` in a JSON text, in order.
std::vector<double> JsonNumbers(const std::string& json, const std::string& key) {
  std::vector<double> out;
  const std::regex re("\"" + key + "\": ([-0-9.eE+]+)");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), re); it != std::sregex_iterator();
       ++it) {
    out.push_back(std::stod((*it)[1]));
  }
  return out;
}

TEST_F(ServiceTest, AThreeGroupOreFileRunsTheSmokeCutterWithItsGroupsAndGrades) {
  const std::string ore = WriteSpec("three.yaml",
                                    "name: three-group test ore\ndensity_kg_m3: 2700\ngroups:\n"
                                    "  - {diameter_mm: 12, mass_fraction: 0.3, grade: 1.5}\n"
                                    "  - {diameter_mm: 6, mass_fraction: 0.3, grade: 2.5}\n"
                                    "  - {diameter_mm: 3, mass_fraction: 0.4, grade: 3.5}\n");
  const std::string json = Client(
      {"sim", "cutter", "--scale", "smoke", "--ore", ore, "--threads", "2", "--format", "json"});
  EXPECT_EQ(JsonNumbers(json, "ore_diameter_mm"), (std::vector<double>{12, 6, 3})) << json;
  // The smoke preset simulates every diameter 4 times larger, and says so beside it.
  EXPECT_EQ(JsonNumbers(json, "simulated_diameter_mm"), (std::vector<double>{48, 24, 12}));
  const std::vector<double> lot = JsonNumbers(json, "lot_mass_kg");
  ASSERT_EQ(lot.size(), 4u) << json;  // three groups, then the lot's total
  // The lot grade is the ore's grades weighted by the lot's masses, computed here by hand.
  const double grades[] = {1.5, 2.5, 3.5};
  double mass = 0, metal = 0;
  for (int g = 0; g < 3; ++g) {
    mass += lot[g];
    metal += lot[g] * grades[g];
  }
  ASSERT_EQ(JsonNumbers(json, "lot_grade_g_t").size(), 1u);
  EXPECT_NEAR(JsonNumbers(json, "lot_grade_g_t")[0], metal / mass, 1e-9 * metal / mass);
  EXPECT_NE(json.find("\"ore\": \"three-group test ore\""), std::string::npos) << json;
}

TEST_F(ServiceTest, ASevenGroupOreSweepRunsThroughServerWorkerAndTables) {
  WriteSpec("seven.yaml",
            "name: seven-group ore\ndensity_kg_m3: 2650\ngrade_unit: g/t\ngroups:\n"
            "  - {diameter_mm: 16, mass_fraction: 0.05, grade: 1.0}\n"
            "  - {diameter_mm: 13, mass_fraction: 0.10, grade: 1.5}\n"
            "  - {diameter_mm: 11, mass_fraction: 0.15, grade: 2.0}\n"
            "  - {diameter_mm: 9, mass_fraction: 0.20, grade: 2.5}\n"
            "  - {diameter_mm: 7, mass_fraction: 0.20, grade: 3.0}\n"
            "  - {diameter_mm: 5, mass_fraction: 0.15, grade: 3.5}\n"
            "  - {diameter_mm: 3.5, mass_fraction: 0.15, grade: 4.0}\n");
  // The spec names the ore file; the client puts the ore in its place for the server.
  const std::string spec = WriteSpec("seven-sweep.yaml",
                                     "name: seven groups\nscenario: cutter\nscale: smoke\n"
                                     "ore: seven.yaml\n"
                                     // Seed 3 puts a 16 mm particle in the lot at both
                                     // apertures (seeds 1, 2 and 4 miss it at one), so the
                                     // table has all seven groups at both levels.
                                     "seeds: {policy: paired, first: 3}\n"
                                     "design: {factors: {aperture_mm: [45, 60]}}\n");
  StartServer(0);
  StartWorker("worker-a");
  const int64_t sweep = Submit(spec);
  Client({"watch", std::to_string(sweep), "--server", Address()});
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE state = 'done'"), 2);
  EXPECT_EQ(Query("SELECT COUNT(DISTINCT diameter_mm) FROM tallies"), 7);
  // Every tally carries its group's grade from the ore.
  EXPECT_EQ(Query("SELECT COUNT(*) FROM tallies WHERE grade_g_t = 1.0 + (CASE diameter_mm "
                  "WHEN 16 THEN 0 WHEN 13 THEN 1 WHEN 11 THEN 2 WHEN 9 THEN 3 WHEN 7 THEN 4 "
                  "WHEN 5 THEN 5 WHEN 3.5 THEN 6 END) * 0.5"),
            14);
  const std::string extraction = Client(
      {"table", "extraction", std::to_string(sweep), "--server", Address(), "--format", "csv"});
  EXPECT_EQ(Count(extraction, "\n"), 1 + 2 * 7) << extraction;
  const std::string text =
      Client({"table", "extraction", std::to_string(sweep), "--server", Address()});
  for (const char* size : {"16 mm", "3.5 mm"})
    EXPECT_NE(text.find(size), std::string::npos) << text;
  const std::string bias =
      Client({"table", "bias", std::to_string(sweep), "--server", Address(), "--format", "csv"});
  EXPECT_EQ(Count(bias, "\n"), 1 + 2) << bias;
}

}  // namespace
}  // namespace crosscut::testing
