scenario: sphere_drop
replicates: 10
design: {kind: full_factorial, factors: {drop_height_m: [0.01, 0.02], diameter_mm: [5, 10]}}
