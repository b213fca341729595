#pragma once
// Gy's delimitation of one size group by a cutter run, and the mouth's account of it,
// described once: the record and the table of its fields (name, unit, what it means,
// where it lives). The proto (crosscut.v1.Delimitation, same names and order), the
// server's translation, the results database's tally columns and the client's tallies
// table iterate kDelimitationFields instead of listing the fields again.
// Header only, standard library only: the database uses it without linking the kernel.
#include <array>
#include <cstdint>
#include <string_view>

namespace dem::scenario {

// GroupTally in cutter.h says how each is counted.
struct DelimitationOutcome {
  double ideal_mass_kg = 0.0;      // Q_i W / V
  double delimited_mass_kg = 0.0;  // passed the lip plane between the lips
  int64_t delimited_count = 0, ballistic_count = 0, turned_away_at_edges_count = 0,
          turned_away_in_clear_count = 0, gained_count = 0;
  // What the feed put on the belt of the group: the stream's composition, against which
  // Eq. 1 without the fundamental sampling error weighs the capture (fse_free.h).
  double fed_mass_kg = 0.0;
};

// One field: a mass (kg, `mass` set) or a count (`count` set).
struct DelimitationField {
  std::string_view name;  // the member's, the proto field's and the database column's name
  std::string_view unit;  // "kg", or "1" for a count
  std::string_view description;
  double DelimitationOutcome::*mass = nullptr;
  int64_t DelimitationOutcome::*count = nullptr;
};

// In the proto's field order (crosscut.v1.Delimitation numbers them 1 to 8).
inline constexpr std::array<DelimitationField, 8> kDelimitationFields{{
    {"ideal_mass_kg", "kg", "the group's share of the ideal increment, Q_i W / V (> 0)",
     &DelimitationOutcome::ideal_mass_kg, nullptr},
    {"delimited_mass_kg", "kg", "mass that passed the lip plane between the lips",
     &DelimitationOutcome::delimited_mass_kg, nullptr},
    {"delimited_count", "1",
     "particles that passed the lip plane between the lips: ballistic - turned away + gained",
     nullptr, &DelimitationOutcome::delimited_count},
    {"ballistic_count", "1", "particles heading between the lips in free fall from 2 d_max above",
     nullptr, &DelimitationOutcome::ballistic_count},
    {"turned_away_at_edges_count", "1",
     "heading in, never passed between the lips, within one radius of an edge", nullptr,
     &DelimitationOutcome::turned_away_at_edges_count},
    {"turned_away_in_clear_count", "1",
     "heading in, never passed between the lips, clear of both edges", nullptr,
     &DelimitationOutcome::turned_away_in_clear_count},
    {"gained_count", "1", "heading outside the lips but passed between them all the same",
     nullptr, &DelimitationOutcome::gained_count},
    {"fed_mass_kg", "kg", "mass of the group the feed put on the belt (the stream's composition)",
     &DelimitationOutcome::fed_mass_kg, nullptr},
}};

}  // namespace dem::scenario
