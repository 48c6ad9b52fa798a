# Brazilian disc test (indirect tension) (crushlab material-test; keys in assets/README.md,
# "Material tests"). The material is the impact scenario's cohesive particle: its sub-spheres,
# packing, bonding rule and Table 3's bond classes (one of the four part classes drawn per bond,
# the particle's 10 % defects); no crack surfaces (those belong to the particle, not the rock).
schema: 1
name: brazilian
test: brazilian
seed: 1
material_from: ../scenarios/impact.yaml
specimen:
  diameter_m: 0.020      # our choice: t/D = 0.5 (ISRM 1978)
  length_m: 0.010        # the disc's thickness
  packing: random
loading:
  platen_speed_m_s: 0.05 # each platen; strain rate 2 v / L = 5 /s
  ramp_s: 2.0e-4         # the speed is reached linearly over this time
  gap_m: 1.0e-5
  stop_below_peak: 0.9   # BTS at the first failure: the first 10 % drop from the running peak (ISRM 1978:
                         # the load at which the disc fails). This material keeps loading after that drop
                         # (it crushes under the platens and re-stiffens), so a later, higher peak is no split
  max_strain: 0.1
  samples: 500
  quasi_static_check: true
platens: {file: ../meshes/plate.obj, scale: 0.001, material: steel}
