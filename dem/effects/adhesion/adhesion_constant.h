#pragma once
#include "dem/effects/effect.h"

namespace dem {
EffectEntry AdhesionConstantEffect();
}  // namespace dem
