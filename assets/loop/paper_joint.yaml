# The paper's observations (`crushlab loop --measured assets/measured/paper.yaml --settings
# assets/loop/paper_joint.yaml`) calibrated jointly: the bonded material's stiffness and strength
# factors over a limestone's range (E and UCS from x0.5 to x8 of the model's), the interaction range,
# the rate law and the optical sizing bias on one emulated model (loop_joint.cpp; docs/loop.md, "Joint
# calibration"). fines_lost is held at 0 (not a candidate): fitted at 1 it deletes every model fragment
# below 2.36 mm, a model discrepancy, not a lab effect.
schema: 1
modes:
  # resolution_scale s: sub-sphere and bond-disc radii x s, bond stiffness per area x 1/s (bulk
  # stiffness and strengths kept). The loop's model runs coarser than synth-lab's lab (no inverse crime).
  # reference_scale: the base model also runs at this finer resolution; the difference, beyond its noise,
  # is the measured resolution floor per observable (loop.json -> resolution_floors). Each mode's
  # reference is its synth-lab lab's resolution: the discrepancy such data has by construction. Against
  # a converged model (and a real lab) it is larger: x1.5 against x1.0 measured psd 0.12 per class, sand
  # ratio 0.15, crushing ratio 17 %, pieces 0.6 on the quick lab's five conditions (2026-12-18), too coarse to resolve
  # measurement effects on the PSD; compare real data in full mode.
  quick: {resolution_scale: 1.5, repeats: 3, seed_base: 1000, reference_scale: 1.3}
  full:  {resolution_scale: 1.0, repeats: 5, seed_base: 1000, reference_scale: 0.85}
  lab_quick: {resolution_scale: 1.3, repeats: 4, seed_base: 500000}    # synth-lab --quick
  lab_full:  {resolution_scale: 0.85, repeats: 5, seed_base: 500000}   # synth-lab
floors:            # added in quadrature to the standard errors: the model's resolution tolerance, the scale's precision
  psd_abs: 0.003             # mass fraction per sieve class: abs + rel x the measured fraction
  psd_rel: 0.05
  pieces: 0.5                # fragments above 4.75 mm
  crushing_ratio_rel: 0.08   # relative
  sand_ratio: 0.02           # mass fraction
  velocity_rel: 0.003        # relative
  mass_share: 0.03           # mass fraction
  material_rel: 0.05         # material tests' macro values (UCS, E, nu, BTS, UCS/BTS), relative
decision:
  alpha: 0.01                # significance of the chi2 tests (base residual; held-out residual)
  min_improvement: 8.6       # held-out chi2 drop that counts: 6.63 (chi2_1 at 1 %) + 2 per parameter
  penalty_per_parameter: 2.0 # AIC (Akaike 1974)
  alternative_margin: 10.0   # another candidate "as good" (not unique) when its in-sample chi2 is within this of the adopted one's: Burnham & Anderson 2002, sec. 2.6 (Delta AIC > 10: essentially no support)
  fit_leading: 5             # candidates fitted per step, by the share of the residual their signature explains (5 of 9)
  max_effects: 3             # effects adopted at most (forward stepwise selection)
null_calibration:  # the statistics calibrated on null data (docs/loop.md, "Statistics calibrated on null data")
  floor_sets: 200            # null sets (the base model's repeats at the reference resolution, bootstrapped, plus the data's noise): every floor x f so their median chi2 is chi2_N's; p calibrated on them
  decision_sets: 50          # of them, the first this many through the first selection step: the threshold and the false-find rate (0: not measured)
  seed: 7
  min_floor_scale: 1.0       # f is at least this: 1 widens the floors where the null needs, never narrows them (docs/loop.md says why)
fines_below_mm: 2.36
joint:                       # a Latin hypercube of joint runs, a Gaussian process per measured number, history-matching waves
  design_points: 16          # the first wave (the base model is run besides)
  waves: 2                   # history-matching waves after it
  wave_points: 6             # runs per wave: the emulated best fit, then non-implausible points farthest from the runs so far
  implausibility: 3.0        # non-implausible: every informative number within 3 sigma (emulator variance included)
  validation_points: 24      # a Latin hypercube of its own, predicted then run, never trained on: the emulator's unbiased held-out check (8 gave 86 % of 104 numbers, 24 80 % of 312)
  seed: 11
candidates:                  # the joint parameters (0 is the model as given; grid: the signature's points)
  stiffness_scale: {lo: -1.0, hi: 3.0, grid: [1.0, 2.0, 3.0]}       # theta = log2 k_E: moduli and bond stiffness x k_E
  strength_scale: {lo: -1.0, hi: 3.0, grid: [1.0, 2.0, 3.0]}        # theta = log2 k_s: every bond's strengths x k_s
  interaction_range: {lo: 0.0, hi: 0.5, grid: [0.1, 0.2, 0.35, 0.5]}  # theta: bonds up to (1.05 + theta) (r_a + r_b)
  rate_strength: {lo: 0.0, hi: 1.0, grid: [0.1, 0.3, 0.6, 1.0]}      # theta = a: DIF = min(4, 1 + a log10(eps_dot / 10 /s))
  sizing_bias: {lo: -0.3, hi: 0.3}                                 # optical sizes above 4.75 mm x (1 + s)
