#pragma once
#include "dem/effects/effect.h"

namespace dem {
EffectEntry HystereticLinearEffect();
}  // namespace dem
