#pragma once
#include "dem/effects/effect.h"

namespace dem {
EffectEntry RollingConstantEffect();
}  // namespace dem
