#include "dem/effects/adhesion/adhesion_constant.h"

#include "dem/effects/adhesion/constant_adhesion_law.h"

namespace dem {

EffectEntry AdhesionConstantEffect() {
  EffectInfo info;
  info.name = "adhesion_constant";
  info.slot = Slot::kAdhesion;
  info.scope = Scope::kParticleParticle;
  info.summary =
      "constant particle-particle attraction f m_eff g while the gap is below the adhesive "
      "distance (no contact needed)";
  info.citation = constant_adhesion::kCitation;
  info.params = constant_adhesion::CommonParams();
  info.params.push_back(
      {"effective_mass", "-", "m_eff of a particle pair", 0, 0, 1, false, "", {"min", "reduced"}});
  return {info, {.make_contact = constant_adhesion::Make}};
}

}  // namespace dem
