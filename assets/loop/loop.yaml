# Settings of the model-measurement loop (`crushlab loop`, `crushlab synth-lab`); SI units unless a key
# says otherwise. Documented in loop/include/crushlab/loop/model_loop.hpp and the README's loop section.
schema: 1
modes:
  # resolution_scale s: sub-sphere and bond-disc radii x s, bond stiffness per area x 1/s (bulk
  # stiffness and strengths kept). The loop's model runs coarser than synth-lab's lab (no inverse crime).
  quick: {resolution_scale: 1.5, repeats: 3, seed_base: 1000}
  full:  {resolution_scale: 1.0, repeats: 5, seed_base: 1000}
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
decision:
  alpha: 0.01                # significance of the chi2 tests (base residual; held-out residual)
  explained_share: 0.75      # or: the held-out chi2 removed for an effect to count as explaining
  min_improvement: 8.6       # held-out chi2 drop that counts: 6.63 (chi2_1 at 1 %) + 2 per parameter
  penalty_per_parameter: 2.0 # AIC (Akaike 1974)
  fit_leading: 4             # candidates fitted, by the share of the residual their signature explains
fines_below_mm: 2.36         # fines_lost acts on the mass passing this sieve (single sub-spheres pass it)
reference_diameter_m: 0.015  # size_strength: D_ref, where the bond strengths hold as given
candidates:                  # one fitted parameter each; 0 is the base model
  size_strength: {lo: 0.0, hi: 1.2, grid: [0.3, 0.6, 1.2]}       # theta = 3 / m: strength ~ D^-theta
  rate_strength: {lo: 0.0, hi: 0.01, grid: [0.001, 0.003, 0.01]}  # theta = 1 / eps_dot_0 (s), n = 1
  comminution:   {lo: 0.0, hi: 0.02}                            # theta = 1 / e_c (kg/J), e_0 = 0, t10 = 0.3
  velocity_bias: {lo: -0.2, hi: 0.2}                            # b: measured = true (1 + b)
  fines_lost:    {lo: 0.0, hi: 1.0}                             # share of the fines lost in collection
  sizing_bias:   {lo: -0.3, hi: 0.3}                            # optical sizes above 4.75 mm x (1 + s)
