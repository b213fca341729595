// The scene file reader (docs/scene-format.md): any bytes give a Scene or an error, never
// a crash, a hang or undefined behaviour.
#include <string>

#include "dem/scene/scene.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // No base directory: an STL wall named in the input is looked up nowhere.
  (void)dem::ParseScene(text, "fuzz.yaml", "/nonexistent");
  return 0;
}
