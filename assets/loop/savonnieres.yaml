# Settings of the loop on a rock's measured strengths (`crushlab loop --measured
# assets/measured/savonnieres.yaml --model assets/scenarios/savonnieres.yaml --settings
# assets/loop/savonnieres.yaml`): the keys of loop.yaml (documented there), the candidates a rock test
# can reveal — the material's calibration factors and the rate law; bond friction is not among them: at
# tan(phi_b) = 1.2 the SHPB specimen still hardens at 3 % strain —, no impact design grid (the rock
# tests hold no shot to make next); the candidates calibrated jointly on an emulator (loop_joint.cpp).
schema: 1
modes:
  # resolution_correction: each number's model mean + the base model's paired difference (reference -
  # this resolution, over the floor seeds), its standard error beside the settings' floor, in place of
  # the measured floor (Kennedy & O'Hagan 2000; docs/loop.md, "The resolution correction"); needs
  # floor_repeats >= 5. Measured in quick mode only (2026-12-25); full mode keeps the measured floors.
  quick: {resolution_scale: 1.5, repeats: 3, seed_base: 1000, reference_scale: 1.3, floor_repeats: 10, resolution_correction: true}
  full:  {resolution_scale: 1.0, repeats: 5, seed_base: 1000, reference_scale: 0.85}
floors:
  material_rel: 0.05         # the rock tests' macro values and dynamic strengths, relative
decision:
  alpha: 0.01
  min_improvement: 8.6
  penalty_per_parameter: 2.0
  alternative_margin: 10.0
  fit_leading: 4
  max_effects: 3
null_calibration: {floor_sets: 200, decision_sets: 50, seed: 7, min_floor_scale: 1.0}
joint: {design_points: 16, waves: 2, wave_points: 6, implausibility: 3.0, validation_points: 24, seed: 11}  # validation_points: predicted then run, never trained on (6 gave 87 % of 90 numbers, 12 92 % of 180, 24 95 % of 360)
candidates:                  # every one a parameter of the joint calibration (0 is the model as given; grid: the signature's points)
  strength_scale: {lo: -1.0, hi: 0.6, grid: [0.1, 0.2, 0.35, 0.6]}    # theta = log2 k: every bond's strengths x k (x0.5 .. x1.52)
  stiffness_scale: {lo: -0.3, hi: 0.6, grid: [0.1, 0.2, 0.35, 0.6]}   # theta = log2 k: the moduli and bond stiffness x k
  rate_strength: {lo: 0.0, hi: 0.15, grid: [0.02, 0.05, 0.1, 0.15], keys: {threshold_rate_s: 1.0e-5, averaging_time_s: 5.0e-6}}  # theta = a: DIF = min(4, 1 + a log10(eps_dot / 1e-5 /s)) per bond, from the lab's quasi-static rate up (the static tests stand for it: physical_rate_s); eps_dot averaged over 5 us (about one bond's natural period at the quick resolution)
