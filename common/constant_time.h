#pragma once
// Secret comparison whose time does not depend on where the strings differ, so that a
// bearer token or a lease's attempt token cannot be found byte by byte from timing.
#include <string_view>

namespace crosscut {

// True when a and b are equal. Only the lengths leak (a token's length is no secret).
inline bool SameSecret(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t k = 0; k < a.size(); ++k) diff |= static_cast<unsigned char>(a[k] ^ b[k]);
  return diff == 0;
}

}  // namespace crosscut
