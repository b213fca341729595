#pragma once
#include "dem/effects/effect.h"

namespace dem {
EffectEntry LinearDashpotEffect();
}  // namespace dem
