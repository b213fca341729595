#pragma once
// The composite contact model: the effects of a model spec bound per material pair,
// computed slot by slot over a block of contacts. The one hand-off between slots,
// the load that caps friction and rolling, is made here.
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/effects/effect.h"
#include "dem/material.h"
#include "dem/model_spec.h"

namespace dem {

class ContactModel {
 public:
  static absl::StatusOr<std::unique_ptr<ContactModel>> Bind(
      const ModelSpec& spec, const std::vector<Material>& materials,
      const std::vector<ParamOverride>& overrides, BindContext context);

  // Fills normal/tangential forces and rolling torques of a block whose contacts are
  // all particle-particle (wall = false) or all particle-wall (wall = true).
  void ComputeBlock(ContactBlock& block, bool wall) const;

  int history_size() const { return history_size_; }
  // Per history entry: does it change sign when owner and partner swap?
  const std::vector<bool>& history_flips() const { return history_flips_; }
  double interaction_range() const { return interaction_range_; }
  const NormalEffect& normal() const { return *normal_; }
  const std::vector<std::unique_ptr<BodyEffect>>& body_effects() const { return body_; }
  const BindContext& context() const { return context_; }

 private:
  struct BoundContact {
    std::unique_ptr<ContactEffect> effect;
    Scope scope;
  };
  BindContext context_;
  std::unique_ptr<NormalEffect> normal_;
  std::unique_ptr<ContactEffect> tangential_, rolling_;
  std::vector<BoundContact> adhesion_;
  std::vector<std::unique_ptr<BodyEffect>> body_;
  FrictionLoad friction_load_ = FrictionLoad::kRepulsive;
  int history_size_ = 0;
  std::vector<bool> history_flips_;
  double interaction_range_ = 0.0;
};

// Parameter values of one effect for every pair type: defaults, then the model spec,
// then "follows" links, then interaction-pair overrides.
absl::StatusOr<std::vector<ParamValues>> ResolvePairParams(
    const EffectUse& use, const std::vector<ParamOverride>& overrides, ModelSpec& spec_for_lookup,
    int material_count);

}  // namespace dem
