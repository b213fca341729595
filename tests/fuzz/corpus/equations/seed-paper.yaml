# The paper's calibration (Magalhaes et al. 2021, section 4.2): the factors of its
# Table 1, the regressions of its Eqs. 2-5 (natural units, all interactions) and the
# targets and limits of its Table 5. `crosscut calibrate optimize --equations` on this
# file reproduces its Table 6 (docs/calibration.md).
factors:
  - {name: rolling_friction, symbol: A, low: 0.1, high: 0.9}
  - {name: sliding_friction, symbol: B, low: 0.1, high: 0.9}
  - {name: attractive_force, symbol: C, low: 0.5, high: 1.0}
responses:
  - name: lifting_cylinder.repose_angle_deg     # Eq. 2, R^2 96.61 %
    equation: "8.39 + 9.84*A - 7.03*B + 5.5*C + 32.81*A*B + 2.5*A*C + 16.25*B*C - 37.5*A*B*C"
    low: 12
    target: 29
    high: 34
  - name: shear_box.internal_friction_angle_deg  # Eq. 3, R^2 99.95 %
    equation: "20.79 + 8.98*A + 13.36*B + 6.42*C - 2.34*A*B - 11.72*A*C - 10.47*B*C + 79.69*A*B*C"
    low: 25
    target: 59
    high: 90
  - name: draw_down.repose_angle_deg             # Eq. 4, R^2 98.14 %
    equation: "26.5 - 6.88*A + 0.62*B - 5.91*C + 12.5*A*B + 9.38*A*C + 11.88*B*C + 6.2*A*B*C"
    low: 22
    target: 28
    high: 50
  - name: draw_down.internal_friction_angle_deg  # Eq. 5, R^2 98.83 %
    equation: "25.39 + 1.72*A + 17.34*B + 3.97*C + 20.3*A*B + 2.81*A*C - 3.44*B*C + 9.4*A*B*C"
    low: 28
    target: 67
    high: 70
