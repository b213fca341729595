#pragma once
#include "dem/effects/effect.h"

namespace dem {
EffectEntry RollingEpsdEffect();
}  // namespace dem
