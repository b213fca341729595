# The ore of Magalhaes et al. (2021), Minerals 11:978: the size groups and gold grades of
# its Table 4 and the particle density of its Table 3 (2.83 g/cm^3). crosscut's default ore;
# a test checks this file equals the built-in one.
name: paper (Magalhaes et al. 2021, Table 4)
density_kg_m3: 2830
grade_unit: g/t
groups:
  - {diameter_mm: 15.0, mass_fraction: 0.05, grade: 1.98}
  - {diameter_mm: 13.3, mass_fraction: 0.15, grade: 2.23}
  - {diameter_mm: 10.0, mass_fraction: 0.30, grade: 2.77}
  - {diameter_mm: 6.3, mass_fraction: 0.25, grade: 2.47}
  - {diameter_mm: 2.5, mass_fraction: 0.25, grade: 3.54}
