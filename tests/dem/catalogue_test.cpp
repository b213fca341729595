// The catalogue is complete: every effect file is registered, and every registered
// effect has an analytic validation case of its own.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "dem/effects/effect.h"
#include "dem/validation/validation.h"

namespace dem {
namespace {

TEST(EffectCatalogue, EveryEffectFileIsRegistered) {
  const std::filesystem::path root = std::filesystem::path(CROSSCUT_SOURCE_DIR) / "dem" / "effects";
  int files = 0;
  for (const auto& slot_dir : std::filesystem::directory_iterator(root)) {
    if (!slot_dir.is_directory()) continue;
    for (const auto& file : std::filesystem::directory_iterator(slot_dir)) {
      if (file.path().extension() != ".cpp") continue;
      ++files;
      const std::string stem = file.path().stem().string();
      const EffectEntry* entry = FindEffect(stem);
      ASSERT_NE(entry, nullptr) << file.path() << " is not registered in builtin_effects.cpp";
      EXPECT_EQ(SlotName(entry->info.slot), slot_dir.path().filename().string())
          << stem << " lives in the folder of another slot";
    }
  }
  EXPECT_EQ(files, static_cast<int>(EffectCatalogue().size()));
}

TEST(EffectCatalogue, EveryEffectHasAValidationCase) {
  std::set<std::string> validated;
  for (const ValidationCase& c : ValidationCases()) validated.insert(c.effects.begin(), c.effects.end());
  for (const EffectEntry& e : EffectCatalogue()) {
    EXPECT_TRUE(validated.count(e.info.name)) << e.info.name << " has no validation case";
  }
}

TEST(EffectCatalogue, EveryParameterHasUnitRangeAndDescription) {
  for (const EffectEntry& e : EffectCatalogue()) {
    for (const ParamSpec& p : e.info.params) {
      EXPECT_FALSE(p.unit.empty()) << e.info.name << "." << p.name;
      EXPECT_FALSE(p.description.empty()) << e.info.name << "." << p.name;
      EXPECT_LE(p.min, p.max) << e.info.name << "." << p.name;
      if (!p.required && p.follows.empty()) {
        EXPECT_GE(p.default_value, p.min) << e.info.name << "." << p.name;
        EXPECT_LE(p.default_value, p.max) << e.info.name << "." << p.name;
      }
    }
  }
}

}  // namespace
}  // namespace dem
