name: chaos
scenario: cutter
scale: smoke
replicates: 4
base: {feed_t_h: 40, simulated_width_m: 0.1}
design: {factors: {aperture_mm: [45, 60, 75]}}
