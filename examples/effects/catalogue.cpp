// The example effects' catalogue rows: what builtin_effects.cpp's table is to the built-in
// effects. They are added to the catalogue of the tutorial's test binary only (main.cpp),
// so the default crosscut never offers them.
#include "dem/effects/effect.h"

namespace dem {

EffectEntry DmtAdhesionEffect();
EffectEntry RollingViscousEffect();

std::vector<EffectEntry> ExampleEffects() {
  return {
      DmtAdhesionEffect(),
      RollingViscousEffect(),
  };
}

}  // namespace dem
