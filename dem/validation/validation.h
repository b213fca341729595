#pragma once
// Analytic self-tests of the contact laws (MercuryDPM's idea made a command):
// each case simulates a small system whose answer is known in closed form.
#include <functional>
#include <string>
#include <vector>

namespace dem {

struct ValidationRecord {
  std::string name;      // begins with its kind: restitution_, incline_, rolling_, ...
  double expected = 0.0;
  double measured = 0.0;
  double tolerance = 0.0;  // absolute, in the unit of the values
  std::string unit;
  bool pass = false;
};

struct ValidationCase {
  std::string name;                  // kind_description
  std::vector<std::string> effects;  // the catalogued effects this case validates
  std::function<std::vector<ValidationRecord>()> run;
};

const std::vector<ValidationCase>& ValidationCases();

// Record with pass = |measured - expected| <= tolerance.
ValidationRecord Check(std::string name, double expected, double measured, double tolerance,
                       std::string unit);

}  // namespace dem
