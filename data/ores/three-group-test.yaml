# A three-group test ore (issue 15's example): fewer, coarser-to-finer groups than the
# paper's, with the fines the richest.
name: three-group test ore
density_kg_m3: 2700
groups:
  - {diameter_mm: 12, mass_fraction: 0.3, grade: 1.5}
  - {diameter_mm: 6, mass_fraction: 0.3, grade: 2.5}
  - {diameter_mm: 3, mass_fraction: 0.4, grade: 3.5}
