// The one registration table of the physics catalogue. A test checks that every
// effect file under dem/effects/ is listed here and has a validation case.
#include "dem/effects/adhesion/adhesion_constant.h"
#include "dem/effects/adhesion/adhesion_wall.h"
#include "dem/effects/adhesion/capillary_bridge.h"
#include "dem/effects/body/air_drag.h"
#include "dem/effects/body/gravity.h"
#include "dem/effects/effect.h"
#include "dem/effects/normal/hysteretic_linear.h"
#include "dem/effects/normal/linear_dashpot.h"
#include "dem/effects/rolling/rolling_constant.h"
#include "dem/effects/rolling/rolling_epsd.h"
#include "dem/effects/tangential/coulomb_spring.h"

namespace dem {

const std::vector<EffectEntry>& EffectCatalogue() {
  static const std::vector<EffectEntry> catalogue = {
      HystereticLinearEffect(), LinearDashpotEffect(),  CoulombSpringEffect(),
      RollingConstantEffect(),  RollingEpsdEffect(),    AdhesionConstantEffect(),
      AdhesionWallEffect(),     CapillaryBridgeEffect(), GravityEffect(),
      AirDragEffect(),
  };
  return catalogue;
}

const EffectEntry* FindEffect(const std::string& name) {
  for (const EffectEntry& entry : EffectCatalogue()) {
    if (entry.info.name == name) return &entry;
  }
  return nullptr;
}

const char* SlotName(Slot slot) {
  switch (slot) {
    case Slot::kNormal: return "normal";
    case Slot::kTangential: return "tangential";
    case Slot::kRolling: return "rolling";
    case Slot::kAdhesion: return "adhesion";
    case Slot::kBody: return "body";
  }
  return "?";
}

int EffectInfo::ParamIndex(const std::string& param_name) const {
  for (size_t k = 0; k < params.size(); ++k) {
    if (params[k].name == param_name) return static_cast<int>(k);
  }
  return -1;
}

}  // namespace dem
