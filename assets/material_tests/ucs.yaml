# Uniaxial compression of a bonded cylinder (crushlab material-test; keys in assets/README.md,
# "Material tests"). The material is the impact scenario's cohesive particle: its sub-spheres,
# packing, bonding rule and Table 3's bond classes (one of the four part classes drawn per bond,
# the particle's 10 % defects); no crack surfaces (those belong to the particle, not the rock).
schema: 1
name: ucs
test: ucs
seed: 1
material_from: ../scenarios/impact.yaml
specimen:
  diameter_m: 0.010      # our choice: L/D = 2 (ISRM 1979 asks 2.5-3; 2 keeps the test under a minute)
  length_m: 0.020
  packing: random
loading:
  platen_speed_m_s: 0.05 # each platen; strain rate 2 v / L = 5 /s
  physical_rate_s: 1.0e-5  # the lab test it stands for (Savonnieres' UCS tests, ISRM's ~1e-5 /s): a rate law sees bond rates x 1e-5 / 5
  ramp_s: 2.0e-4         # the speed is reached linearly over this time
  gap_m: 1.0e-5
  stop_below_peak: 0.7
  max_strain: 0.05
  samples: 500
  quasi_static_check: true
platens: {file: ../meshes/plate.obj, scale: 0.001, material: steel}
