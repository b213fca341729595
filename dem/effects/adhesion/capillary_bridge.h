#pragma once
#include "dem/effects/effect.h"

namespace dem {
EffectEntry CapillaryBridgeEffect();
}  // namespace dem
