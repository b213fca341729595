#pragma once
#include "dem/effects/effect.h"

namespace dem {
EffectEntry GravityEffect();
}  // namespace dem
