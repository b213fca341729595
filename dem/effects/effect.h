#pragma once
// What a physical effect is (name, slot, typed parameters, citation) and the
// block interface through which it is computed. An effect sees the kinematics
// of a block of contacts, its own slice of per-contact history, and writes the
// output field of its slot; it never reads another effect's private state.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "dem/validation/record.h"
#include "dem/vec.h"

namespace dem {

enum class Slot : uint8_t { kNormal, kTangential, kRolling, kAdhesion, kBody };
const char* SlotName(Slot slot);

// Which contacts a contact effect applies to.
enum class Scope : uint8_t { kParticleParticle, kParticleWall, kBoth };

// The quantities of an ore model that calibration, the ore file's shortcuts and the
// model-vs-measurement loop address without knowing which effect carries them: a
// parameter answers to one by declaring it (ParamSpec::role), not by its spelling.
inline constexpr const char* kRollingFriction = "rolling_friction";
inline constexpr const char* kSlidingFriction = "sliding_friction";
inline constexpr const char* kAttractiveForce = "attractive_force";

// A span of a parameter's values, [lo, hi].
struct Span {
  double lo = 0.0, hi = 0.0;
};

// Declared with designated initialisers, so that every field is bound by its name.
struct ParamSpec {
  std::string name;
  std::string unit;  // SI; "-" for dimensionless
  std::string description;
  double default_value = 0.0;
  double min = 0.0;
  double max = 0.0;
  bool required = false;               // no default: the model spec must give it
  std::string follows;                 // unset: takes the value of this other parameter
  std::vector<std::string> choices;    // non-empty: a named option, value = index
  bool per_pair = true;                // may an interaction pair override it?
  std::string role;                    // kRollingFriction, ...: the calibration quantity it is
  // The values the model-vs-measurement loop may try when it asks whether this effect is
  // what the data miss (inside [min, max]); absent: the parameter is not a diagnosis knob.
  std::optional<Span> diagnose;
};

// A property every material of a scene carries for this effect (a surface energy, a
// liquid content): read from the materials of a scene or ore file by its name, with no
// edit to the readers, and handed to the effect through BindContext::MaterialValue.
struct MaterialProperty {
  std::string name;
  std::string unit;
  std::string description;
  double default_value = 0.0;
  double min = 0.0;
  double max = 0.0;
};

// What one effect of a contact hands to those computed after it (ContactBlock's hand-off
// fields). A normal law writes the first three; the contact model derives the friction
// load from the normal and adhesion forces; adhesion effects add to adhesion_force.
enum class Handoff : uint8_t {
  kNormalStiffness,
  kNormalDamping,
  kNormalForce,
  kAdhesionForce,
  kFrictionLoad,
};
const char* HandoffName(Handoff handoff);

// A hand-off an effect reads; `only_when` names one of its own choice parameters when
// the read happens only for choices other than the first (coulomb_spring's dashpot).
struct HandoffRead {
  Handoff what;
  std::string only_when;
};

struct EffectInfo {
  std::string name;
  Slot slot = Slot::kNormal;
  Scope scope = Scope::kBoth;
  std::string summary;
  std::string citation;
  std::vector<ParamSpec> params;
  int history_size = 0;  // doubles of per-contact history this effect keeps
  // History entries (indices into the effect's slice) that change sign when the contact
  // is seen from the other particle (a force or torque on i), so that a pair may change
  // owner between neighbour-list builds.
  std::vector<int> odd_history;
  std::vector<Handoff> writes;  // hand-offs it provides (a normal law: stiffness, ...)
  std::vector<HandoffRead> reads;  // hand-offs it needs; checked when a model is bound
  std::vector<MaterialProperty> material_properties;
  int ParamIndex(const std::string& param_name) const;
};

// Parameter values of one effect, resolved for one interaction pair, in schema order.
using ParamValues = std::vector<double>;

// One pair type's parameter values read by name: effects bind their parameters through it,
// never by position. A name outside the schema is a programming error the effect's own
// test meets first, so it aborts with the effect's and the parameter's names.
class NamedValues {
 public:
  NamedValues(const EffectInfo& info, const ParamValues& values) : info_(info), values_(values) {}
  double operator[](const std::string& name) const;
  int Choice(const std::string& name) const { return static_cast<int>((*this)[name]); }
  bool On(const std::string& name) const { return (*this)[name] > 0.5; }

 private:
  const EffectInfo& info_;
  const ParamValues& values_;
};

inline constexpr int kBlockCapacity = 64;

// Kinematics and outputs of up to kBlockCapacity contacts, structure of arrays.
// Normal n points from j to i; overlap s > 0 in contact, s < 0 is a gap.
struct ContactBlock {
  int count = 0;
  double dt = 0.0;
  bool compute_energy = false;

  uint16_t pair_type[kBlockCapacity];
  bool is_wall[kBlockCapacity];
  double overlap[kBlockCapacity];
  Vec3 normal[kBlockCapacity];
  double normal_velocity[kBlockCapacity];  // (v_i - v_j).n, > 0 separating
  Vec3 tangential_velocity[kBlockCapacity];  // relative slip velocity at the contact point
  Vec3 rolling_velocity[kBlockCapacity];     // tangential part of w_i - w_j
  double radius_i[kBlockCapacity], radius_j[kBlockCapacity];  // wall: radius_j = radius_i
  double mass_i[kBlockCapacity], mass_j[kBlockCapacity];      // wall: mass_j = 0
  double reduced_radius[kBlockCapacity], reduced_mass[kBlockCapacity];
  double reduced_inertia[kBlockCapacity];
  double lever_i[kBlockCapacity], lever_j[kBlockCapacity];  // centre to contact point, m
  double* history[kBlockCapacity];  // the contact's whole record; effects add their offset

  // Hand-offs, written in slot order: normal, adhesion, (composite), tangential, rolling.
  double normal_stiffness[kBlockCapacity];  // loading stiffness, N/m
  double normal_damping[kBlockCapacity];    // viscous coefficient, N s/m (0 if none)
  double normal_force[kBlockCapacity];      // contact force along n, N (> 0 repulsive)
  double adhesion_force[kBlockCapacity];    // along n, N (< 0 attractive)
  double friction_load[kBlockCapacity];     // the load that caps friction and rolling, N
  Vec3 tangential_force[kBlockCapacity];
  Vec3 rolling_torque[kBlockCapacity];
  // Recoverable spring energy (diagnostics), J: written only when compute_energy is set.
  double elastic_energy[kBlockCapacity];
};


// What an effect may know about the scene when it binds its parameters.
struct BindContext {
  int material_count = 0;
  std::vector<double> youngs_modulus;  // per material, Pa
  std::vector<double> poisson_ratio;   // per material
  double smallest_radius = 0.0;        // m, over the particles of the scene
  double largest_radius = 0.0;         // m
  // Magnitude of the model's gravity effect, m/s^2; 0 when the model has none. Effects that
  // scale with weight (adhesion_constant, adhesion_wall) read it.
  double gravity = 0.0;
  // Per material, the values of the model's declared material properties, by name.
  std::vector<std::map<std::string, double>> material_properties;
  int PairType(int a, int b) const { return a * material_count + b; }
  // A declared material property of material `material` (its default when the scene
  // gave none; the binder fills every declared one).
  double MaterialValue(int material, const std::string& name) const;
};

class ContactEffect {
 public:
  virtual ~ContactEffect() = default;
  virtual void Compute(ContactBlock& block) const = 0;
  // Largest surface gap at which the effect still acts (0: contact only), m.
  virtual double InteractionRange() const { return 0.0; }
  // Why the effect, as bound, cannot act in this scene ("" when it can): the model's
  // Bind turns it into an error.
  virtual std::string BindProblem() const { return ""; }
  void SetHistoryOffset(int offset) { history_offset_ = offset; }

 protected:
  int history_offset_ = 0;
};

// A normal law also tells the time scales that fix the time step.
class NormalEffect : public ContactEffect {
 public:
  struct PairProbe {
    int pair_type;
    bool is_wall;
    double radius_i, radius_j, mass_i, mass_j;
  };
  // Shortest stage of a binary impact that the integrator must resolve, s.
  virtual double ResolvedTime(const PairProbe& probe) const = 0;
  // Full duration of a binary impact, s (reported).
  virtual double ContactDuration(const PairProbe& probe) const = 0;
};

struct ParticleStore;

class BodyEffect {
 public:
  virtual ~BodyEffect() = default;
  virtual void AddForces(const ParticleStore& particles, size_t begin, size_t end,
                         Vec3* force) const = 0;
  // Potential energy of particle k in this field, J (0 for dissipative fields).
  virtual double PotentialEnergy(const ParticleStore&, size_t) const { return 0.0; }
};

// Creates the computing object of an effect from its parameters resolved per pair type.
struct EffectFactory {
  std::unique_ptr<NormalEffect> (*make_normal)(const BindContext&, const std::vector<ParamValues>&) =
      nullptr;
  std::unique_ptr<ContactEffect> (*make_contact)(const BindContext&,
                                                 const std::vector<ParamValues>&) = nullptr;
  std::unique_ptr<BodyEffect> (*make_body)(const BindContext&, const ParamValues&) = nullptr;
};

// The analytic check of one effect, beside it in its .cpp: what `crosscut validate` runs.
struct EffectValidation {
  std::string name;  // kind_description, e.g. restitution_linear_dashpot
  std::vector<ValidationRecord> (*run)() = nullptr;
};

struct EffectEntry {
  EffectInfo info;
  EffectFactory factory;
  EffectValidation validation;
};

// The catalogue: every built-in effect, one row each (effects/builtin_effects.cpp), then
// the rows a binary added of its own.
const std::vector<EffectEntry>& EffectCatalogue();
const EffectEntry* FindEffect(const std::string& name);
// Every material property some catalogued effect declares, once per name: what a scene's
// or ore file's materials may give beside density, Young's modulus and Poisson's ratio.
std::vector<MaterialProperty> DeclaredMaterialProperties();
// Adds a binary's own effects (the tutorial's example effect, in its test binary) after the
// built-in rows. Only before the catalogue's first use, and only new names: otherwise an
// error saying why, and the catalogue is unchanged.
absl::Status AddEffects(const std::vector<EffectEntry>& rows);

}  // namespace dem
