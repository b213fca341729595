# A loose random pack of ore settles under gravity in an open steel box.
# Size distribution of the paper: 15.0 / 13.3 / 10.0 / 6.3 / 2.5 mm at
# 5 / 15 / 30 / 25 / 25 % by mass. The `mass` sets the particle count
# (0.12 kg gives about 1400 particles, most of them the 2.5 mm size;
# 0.17 kg gives about 2000 and runs about twice as long).
name: settling_box
description: random pack settling in an open mesh box
materials:
  ore: {density: 2830, youngs_modulus: 1e7, poisson_ratio: 0.3}
  steel: {density: 7800, youngs_modulus: 1e7, poisson_ratio: 0.3}
model: >-
  normal=hysteretic_linear(restitution=0.3)
  tangential=coulomb_spring(mu_s=0.5)
  rolling=rolling_epsd(mu_r=0.3)
  body=gravity
duration: 0.2
walls:
  - type: box
    name: bin
    material: steel
    min: [0, 0, 0]
    max: [0.06, 0.06, 0.12]
    open_top: true
particles:
  - material: ore
    random_pack:
      min: [0, 0, 0]
      max: [0.06, 0.06, 0.07]
      mass: 0.12
      seed: 1
      sizes:
        - {diameter: 0.0150, mass_fraction: 0.05}
        - {diameter: 0.0133, mass_fraction: 0.15}
        - {diameter: 0.0100, mass_fraction: 0.30}
        - {diameter: 0.0063, mass_fraction: 0.25}
        - {diameter: 0.0025, mass_fraction: 0.25}
output:
  directory: out/settling_box
  state_times: [0, 0.05, 0.1, 0.2]
  energy_interval: 0.01
  contact_interval: 0.01
