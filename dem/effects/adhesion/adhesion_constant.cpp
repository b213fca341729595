#include "dem/effects/adhesion/adhesion_constant.h"

#include "dem/effects/adhesion/constant_adhesion_law.h"

namespace dem {

EffectEntry AdhesionConstantEffect() {
  EffectInfo info;
  info.name = "adhesion_constant";
  info.slot = Slot::kAdhesion;
  info.scope = Scope::kParticleParticle;
  info.summary =
      "constant particle-particle attraction f m_eff g (g: the model's gravity) while the gap "
      "is below the adhesive distance (no contact needed); between particles only, walls need "
      "adhesion_wall";
  info.citation = constant_adhesion::kCitation;
  info.params = constant_adhesion::CommonParams();
  info.params.push_back(
      {"effective_mass", "-", "m_eff of a particle pair", 0, 0, 1, false, "", {"min", "reduced"}});
  return {info, {.make_contact = [](const BindContext& ctx, const std::vector<ParamValues>& v) {
                   return constant_adhesion::Make("adhesion_constant", ctx, v);
                 }}};
}

}  // namespace dem
