#pragma once
// How the .vtu data arrays are stored, chosen by the scenarios' --vtk-format.
#include <string>

#include "absl/status/statusor.h"

namespace dem {

// Ascii text (numbers in their shortest round-trip form), or VTK XML inline binary
// (format="binary": base64 of a UInt64 byte count and the little-endian values,
// header_type="UInt64"): 70 % of the size at smoke, and three times faster for VTK to
// read (the numbers need no parsing).
enum class VtkFormat { kAscii, kBinary };
absl::StatusOr<VtkFormat> ParseVtkFormat(const std::string& name);  // "ascii" or "binary"
const char* VtkFormatName(VtkFormat format);

}  // namespace dem
