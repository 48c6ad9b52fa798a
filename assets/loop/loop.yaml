# Settings of the model-measurement loop (`crushlab loop`, `crushlab synth-lab`); SI units unless a key
# says otherwise. Documented in loop/include/crushlab/loop/model_loop.hpp and docs/loop.md.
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
  # floor_repeats: the seeds of the floors' paired runs (base and reference; 0 = repeats): the floor is an
  # excess over noise, and from 3 paired seeds a change of the simulation's bits draws it anew (0 on one
  # draw, crushing ratio 7.7 % on the next; over 10 seeds 3.0-3.8 % at every time step, docs/performance.md).
  # resolution_correction: each number's model mean + the base model's paired difference (reference -
  # this resolution, over the floor seeds), its standard error beside the settings' floor, in place of
  # the measured floor (Kennedy & O'Hagan 2000; docs/loop.md, "The resolution correction"); needs
  # floor_repeats >= 5. Measured in quick mode only (2026-12-25); full mode keeps the measured floors.
  quick: {resolution_scale: 1.5, repeats: 3, seed_base: 1000, reference_scale: 1.3, floor_repeats: 10, resolution_correction: true}
  full:  {resolution_scale: 1.0, repeats: 5, seed_base: 1000, reference_scale: 0.85, floor_repeats: 10}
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
  penalty_per_parameter: 2.0 # AIC (Akaike 1974); also the held-out drop a candidate adopted on a coherent shift (the targeted test) must exceed
  alternative_margin: 10.0   # another candidate "as good" (not unique) when its in-sample chi2 is within this of the adopted one's: Burnham & Anderson 2002, sec. 2.6 (Delta AIC > 10: essentially no support)
  fit_leading: 5             # candidates fitted per step, by the share of the residual their signature explains (5 of 9)
  max_effects: 3             # effects adopted at most (forward stepwise selection)
  bootstrap_sets: 100        # each adopted parameter's parametric-bootstrap interval: data drawn about the fit with the likelihood's errors, refitted (0: none)
null_calibration:  # the statistics calibrated on null data (docs/loop.md, "Statistics calibrated on null data")
  floor_sets: 200            # null sets (the base model's repeats at the reference resolution, bootstrapped, plus the data's noise): every floor x f so their median chi2 is chi2_N's; p calibrated on them
  decision_sets: 50          # of them, the first this many through the first selection step: the threshold and the false-find rate (0: not measured)
  seed: 7
  min_floor_scale: 1.0       # f is at least this: 1 widens the floors where the null needs, never narrows them (docs/loop.md says why)
fines_below_mm: 2.36         # fines_lost acts on the mass passing this sieve (single sub-spheres pass it)
reference_diameter_m: 0.015  # size_strength: D_ref, where the bond strengths hold as given
design:                      # the grid searched for the shot to make next (a candidate the measured conditions cannot reveal)
  diameters_m: [0.010, 0.015, 0.022]
  speeds_m_s: [20, 35, 50]
candidates:                  # one fitted parameter each; 0 is the base model; a simulated one may add keys: {KEY: VALUE}, the effect's other parameters held fixed
  size_strength: {lo: 0.0, hi: 1.2, grid: [0.3, 0.6, 0.9, 1.2]}  # theta = 3 / m: strength ~ D^-theta
  rate_strength: {lo: 0.0, hi: 1.0, grid: [0.1, 0.3, 0.6, 1.0]}  # theta = a, DIF = min(4, 1 + a log10(eps_dot / 10 /s)) above 10 /s
  bond_friction: {lo: 0.0, hi: 1.2, grid: [0.3, 0.6, 1.2]}       # theta = tan(phi_b): tau_c = c + sigma tan(phi_b) under compression
  interaction_range: {lo: 0.0, hi: 0.5, grid: [0.1, 0.2, 0.35, 0.5]}  # theta: bonds up to (1.05 + theta) (r_a + r_b)
  material_scale: {lo: 0.0, hi: 6.0, grid: [0.5, 1, 1.5, 2, 2.5, 3, 3.5, 4, 5, 6]}  # theta = log2 k: moduli, bond stiffness and strengths x k
  comminution:   {lo: 0.0, hi: 0.02}                            # theta = 1 / e_c (kg/J), e_0 = 0, t10 = 0.3
  velocity_bias: {lo: -0.2, hi: 0.2}                            # b: measured = true (1 + b)
  fines_lost:    {lo: 0.0, hi: 1.0}                             # share of the fines lost in collection
  sizing_bias:   {lo: -0.3, hi: 0.3}                            # optical sizes above 4.75 mm x (1 + s)
