#pragma once
// LIGGGHTS' `model hooke tangential history rolling_friction epsd2` as a crosscut model
// spec: the contact law of the benchmark problem (shared bench spec, section 5.3), used
// by `crosscut bench` and by the validation cases that run the benchmark fill. The dashpot
// takes LIGGGHTS' half-step velocity, so that both codes integrate the same law.
namespace dem {

inline constexpr const char* kLiggghtsBenchmarkLaw =
    "normal=linear_dashpot(restitution=0.3,stiffness=hooke,characteristic_velocity=2,"
    "damping_velocity=half_step) "
    "tangential=coulomb_spring(mu_s=0.5,dashpot=on,spring_update=project) "
    "rolling=rolling_epsd(mu_r=0.3) body=gravity";

}  // namespace dem
