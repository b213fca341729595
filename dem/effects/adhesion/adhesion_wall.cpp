#include "dem/effects/adhesion/adhesion_wall.h"

#include "dem/effects/adhesion/constant_adhesion_law.h"

namespace dem {

EffectEntry AdhesionWallEffect() {
  EffectInfo info;
  info.name = "adhesion_wall";
  info.slot = Slot::kAdhesion;
  info.scope = Scope::kParticleWall;
  info.summary =
      "constant particle-wall attraction f m g (g: the model's gravity) while the gap is below "
      "the adhesive distance; walls only, particle pairs need adhesion_constant";
  info.citation = constant_adhesion::kCitation;
  info.params = constant_adhesion::CommonParams();
  return {info, {.make_contact = [](const BindContext& ctx, const std::vector<ParamValues>& v) {
                   return constant_adhesion::Make("adhesion_wall", ctx, v);
                 }}};
}

}  // namespace dem
