# The loop's SHPB test (assets/measured/savonnieres.yaml): shpb.yaml at rates spanning the measured
# ones, so the model's strength is interpolated in log rate at each test's rate, never extrapolated.
# Dynamic compression as in a split-Hopkinson pressure bar (crushlab material-test; keys in
# assets/README.md, "Material tests"): the far platen at rest (the transmitter bar), the near one
# driven at v = eps_dot L, the stress from the far platen, the two ends' forces compared at the peak.
# Each rate of strain_rates_s is one run; static_rate_s is the quasi-static reference the DIFs are
# taken against; a material with a rate law runs every rate again without it (the model's own
# inertial rate effect). The measured strengths are Rae et al. 2022's Savonnieres limestone
# (assets/measured/savonnieres_limestone/README.md).
schema: 1
name: shpb_loop
test: shpb
seed: 1
material_from: ../scenarios/savonnieres.yaml
measured: ../measured/savonnieres_limestone/strength.csv
specimen:
  diameter_m: 0.020      # our choice, a scaled specimen: L/D = 1 as the data's 40 x 39 mm, at half their size
  length_m: 0.020        # (about 5,000 sub-spheres against the data size's 40,000; see docs/material_tests.md)
  packing: random
loading:
  strain_rates_s: [50, 140, 400]   # the loop's points: the measured rates (57.8-345.5 /s) lie between them
  static_rate_s: 2       # the quasi-static reference
  static_physical_rate_s: 1.0e-5  # ... standing for the lab's UCS tests at 1e-5 /s (a rate law sees bond rates x 1e-5 / 2)
  ramp_s: 6.0e-5         # the incident pulse's rise (pulse shaping, as the lab's): 7.5 elastic transits; at 2e-5 the specimen was out of equilibrium at its peak (R 0.49 at 140 /s, now 0.14) and a rate law hardly moved the 140 /s strength
  stop_below_peak: 0.7
  max_strain: 0.03
  samples: 400
platens: {file: ../meshes/plate.obj, scale: 0.001, material: steel}   # the bars' faces (the 100 mm plate covers the 20 mm specimen)
