name: apertures near the coarsest size   # optional
scenario: cutter          # cutter, lifting_cylinder, shear_box, draw_down, sphere_drop, sphere_roll, sphere_pair; or a list
scale: smoke              # smoke | standard | paper (docs/cutter.md, docs/lab-tests.md)
model: paper              # optional: a named model or a spec; default the ore's, else the paper's (docs/ores.md)
ore: ores/mine.yaml       # optional: an ore file (relative to the spec) or the ore's map; default the paper's
replicates: 3             # 1 to 100
seeds: {policy: paired, first: 1}
base: {velocity_cm_s: 45, feed_t_h: 73}  # parameters every job shares
design:
  kind: one_factor        # one_factor | full_factorial | list
  factors:
    aperture_mm: [15, 22.5, 30, 45, 60]
