#pragma once
#include "dem/effects/effect.h"

namespace dem {
EffectEntry AirDragEffect();
}  // namespace dem
