# A single 10 mm particle, its rotation locked so it slides like a block, on a
# rectangle tilted 30 degrees down towards +x. With mu_s = 0.3 against the steel
# it accelerates at g (sin 30 - 0.3 cos 30) = 2.36 m/s^2 once it has landed; compare
# the particle CSVs (x, vx) with s = a t^2 / 2 and v = a t.
name: incline_slide
description: rotation-locked sphere sliding down a 30 degree incline
materials:
  ore: {density: 2830, youngs_modulus: 1e7, poisson_ratio: 0.3}
  steel: {density: 7800, youngs_modulus: 1e7, poisson_ratio: 0.3}
model: >-
  normal=hysteretic_linear(restitution=0.3)
  tangential=coulomb_spring(mu_s=0.5)
  body=gravity
interactions:
  - between: [ore, steel]
    set: {mu_s: 0.3}
duration: 0.4
walls:
  # 0.5 m long, 0.1 m wide; u runs down the slope: (cos 30, 0, -sin 30) * 0.5 m.
  - type: rectangle
    name: incline
    material: steel
    origin: [0, -0.05, 0]
    u: [0.4330127, 0, -0.25]
    v: [0, 0.1, 0]
    divisions: [10, 2]
particles:
  # 5 cm down the slope, 0.1 mm above the surface (normal (sin 30, 0, cos 30)).
  - material: ore
    rotation_locked: true
    explicit:
      - [0.0458513, 0, -0.0205833, 0.005]
output:
  directory: out/incline_slide
  state_times: [0, 0.1, 0.2, 0.3, 0.4]
  energy_interval: 0.01
  contact_interval: 0.05
