#pragma once
#include "dem/effects/effect.h"

namespace dem {
EffectEntry CoulombSpringEffect();
}  // namespace dem
