scenario: [lifting_cylinder, shear_box]
scale: smoke
model: "normal: hysteretic(e=0.4)"
design:
  kind: list
  runs:
    - {steps_per_stage: 5}
    - {steps_per_stage: 10}
