# A small heap of ore (about 250 particles) rests on a horizontal steel flap, 10 cm
# square, closed in by four side plates. At 0.2 s, once the heap has landed, the flap
# swings open about its hinge (the y axis through the origin) at 6 rad/s up to 90
# degrees and the heap pours out; particles falling 0.5 m below the hinge leave the
# domain and are listed in removed.csv.
name: rotating_flap
description: hinged flap rotating open under a small heap
domain: {min: [-0.3, -0.3, -0.5], max: [0.4, 0.3, 0.3]}
materials:
  ore: {density: 2830, youngs_modulus: 1e7, poisson_ratio: 0.3}
  steel: {density: 7800, youngs_modulus: 1e7, poisson_ratio: 0.3}
model: >-
  normal=hysteretic_linear(restitution=0.3)
  tangential=coulomb_spring(mu_s=0.5)
  rolling=rolling_epsd(mu_r=0.3)
  body=gravity
duration: 0.5
walls:
  - type: rectangle
    name: flap
    material: steel
    origin: [0, -0.05, 0]
    u: [0.1, 0, 0]
    v: [0, 0.1, 0]
    divisions: [4, 4]
    motion:
      type: rotation
      axis_point: [0, 0, 0]
      axis_direction: [0, 1, 0]   # right hand: +x edge swings down
      angular_speed: 6.0          # rad/s
      angle: 1.5707963            # rad, 90 degrees
      start_time: 0.2             # s
  - {type: rectangle, name: back, material: steel, origin: [0, -0.05, 0], u: [0, 0.1, 0], v: [0, 0, 0.1]}
  - {type: rectangle, name: front, material: steel, origin: [0.1, -0.05, 0], u: [0, 0.1, 0], v: [0, 0, 0.1]}
  - {type: rectangle, name: left, material: steel, origin: [0, -0.05, 0], u: [0.1, 0, 0], v: [0, 0, 0.1]}
  - {type: rectangle, name: right, material: steel, origin: [0, 0.05, 0], u: [0.1, 0, 0], v: [0, 0, 0.1]}
particles:
  - material: ore
    random_pack:
      min: [0, -0.05, 0]
      max: [0.1, 0.05, 0.06]
      mass: 0.15
      seed: 3
      sizes:
        - {diameter: 0.010, mass_fraction: 0.5}
        - {diameter: 0.0063, mass_fraction: 0.5}
output:
  directory: out/rotating_flap
  state_times: [0, 0.2, 0.3, 0.4, 0.5]
  energy_interval: 0.02
  contact_interval: 0.02
