// The translation layer: the delimitation fields, described once in
// dem/scenarios/delimitation.h, match crosscut.v1.Delimitation and survive the trips
// worker -> proto -> database row -> proto unchanged.
#include "server/convert.h"

#include <google/protobuf/descriptor.h>
#include <gtest/gtest.h>

namespace crosscut {
namespace {

using dem::scenario::DelimitationField;
using dem::scenario::kDelimitationFields;
using google::protobuf::FieldDescriptor;

TEST(DelimitationFields, EveryEntryIsAFieldOfTheProtoOfItsTypeInTheProtosOrderAndNoneIsMissing) {
  const google::protobuf::Descriptor* proto = v1::Delimitation::descriptor();
  ASSERT_EQ(proto->field_count(), static_cast<int>(kDelimitationFields.size()));
  for (size_t k = 0; k < kDelimitationFields.size(); ++k) {
    const DelimitationField& f = kDelimitationFields[k];
    const FieldDescriptor* field = proto->FindFieldByName(std::string(f.name));
    ASSERT_NE(field, nullptr) << f.name;
    EXPECT_EQ(field->number(), static_cast<int>(k) + 1) << f.name;
    EXPECT_NE(f.mass == nullptr, f.count == nullptr) << f.name << ": a mass or a count";
    EXPECT_EQ(field->cpp_type(),
              f.mass ? FieldDescriptor::CPPTYPE_DOUBLE : FieldDescriptor::CPPTYPE_INT64)
        << f.name;
    EXPECT_EQ(f.unit, f.mass ? "kg" : "1") << f.name;
    EXPECT_FALSE(f.description.empty()) << f.name;
  }
}

TEST(Convert, AScenariosDelimitationReachesTheDatabaseRowAndComesBackFieldForField) {
  dem::scenario::ScenarioOutcome outcome;
  dem::scenario::GroupOutcome group;
  group.diameter_mm = 15;
  group.lot_mass_kg = 2.0;
  group.sample_mass_kg = 0.2;
  group.delimitation = dem::scenario::DelimitationOutcome{0.25, 0.21, 17, 20, 2, 3, 2, 3.5};
  outcome.groups.push_back(group);
  const v1::JobResult sent = ToJobResult(outcome, "kernel-x");
  ASSERT_TRUE(sent.groups(0).has_delimitation());
  EXPECT_EQ(sent.groups(0).delimitation().ideal_mass_kg(), 0.25);
  EXPECT_EQ(sent.groups(0).delimitation().turned_away_in_clear_count(), 3);
  EXPECT_EQ(sent.groups(0).delimitation().gained_count(), 2);
  absl::StatusOr<db::ResultRow> row = ToResultRow(sent);
  ASSERT_TRUE(row.ok()) << row.status();
  ASSERT_TRUE(row->groups[0].delimitation.has_value());
  for (const DelimitationField& f : kDelimitationFields) {
    if (f.mass) {
      EXPECT_EQ((*row->groups[0].delimitation).*f.mass, (*group.delimitation).*f.mass) << f.name;
    } else {
      EXPECT_EQ((*row->groups[0].delimitation).*f.count, (*group.delimitation).*f.count) << f.name;
    }
  }
  EXPECT_EQ(ToJobResult(*row).SerializeAsString(), sent.SerializeAsString());
}

// The fed mass weighs Eq. 1 without the fundamental sampling error: a negative or infinite
// one is refused with the field's name and value, like every other delimitation field.
TEST(Convert, AResultWithANegativeFedMassIsRefusedNamingTheField) {
  v1::JobResult result;
  v1::GroupTally* g = result.add_groups();
  g->set_diameter_mm(15);
  g->set_lot_mass_kg(2.0);
  g->set_sample_mass_kg(0.2);
  v1::Delimitation* d = g->mutable_delimitation();
  d->set_ideal_mass_kg(0.25);
  d->set_delimited_count(1);
  d->set_ballistic_count(1);
  d->set_fed_mass_kg(-1.0);
  absl::StatusOr<db::ResultRow> row = ToResultRow(result);
  ASSERT_FALSE(row.ok());
  EXPECT_NE(row.status().message().find("fed_mass_kg=-1"), std::string::npos) << row.status();
}

}  // namespace
}  // namespace crosscut
