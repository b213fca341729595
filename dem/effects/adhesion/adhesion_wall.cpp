#include "dem/effects/adhesion/adhesion_wall.h"

#include "dem/effects/adhesion/constant_adhesion_law.h"

namespace dem {

EffectEntry AdhesionWallEffect() {
  EffectInfo info;
  info.name = "adhesion_wall";
  info.slot = Slot::kAdhesion;
  info.scope = Scope::kParticleWall;
  info.summary =
      "constant particle-wall attraction f m g while the gap is below the adhesive distance";
  info.citation = constant_adhesion::kCitation;
  info.params = constant_adhesion::CommonParams();
  return {info, {.make_contact = constant_adhesion::Make}};
}

}  // namespace dem
