#pragma once
#include "dem/effects/effect.h"

namespace dem {
EffectEntry AdhesionWallEffect();
}  // namespace dem
