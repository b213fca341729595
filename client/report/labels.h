#pragma once
// Axis labels with units, as the scenarios list them.
#include <string>

namespace crosscut::report {

// The unit of a scenario's observable ("" when unknown or dimensionless).
std::string UnitOf(const std::string& scenario, const std::string& observable);

// `name (unit)`, or `name` alone without a unit.
std::string WithUnit(const std::string& name, const std::string& unit);

}  // namespace crosscut::report
