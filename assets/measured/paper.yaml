# Observations reported by the paper (../shared/seeds/000_dd9a49ef370200a2.txt), each with the
# sentence it comes from. The campaign compares its results with these (paper_comparison.json/.md).
# The paper gives no numeric PSD or ratios in its text (they are in its figures), so the checks are
# its stated counts and trends. `conditions` holds the same statements as numbers for the loop
# (`crushlab loop`): a stated range [lo, hi] of pieces as a uniform over [lo - 0.5, hi + 0.5]
# (mean, std = (hi - lo + 1) / sqrt(12)), "the majority" of the mass in 4.75-13.2 mm as a uniform
# share over [0.5, 1] (0.75 +- 0.144); n = 1: each is one statement, not a mean over known repeats.
schema: 2
name: paper
material: limestone
checks:
  - name: pieces_d15_v20
    kind: pieces
    condition: d15_v20
    expected: [2, 2]
    source: "For impact velocity 20 m/s, ore particles break from the middle into two pieces."
  - name: pieces_d15_v30
    kind: pieces
    condition: d15_v30
    expected: [3, 4]
    source: "When impact velocity is increased to 30 m/s, the particles break into 3-4 parts."
  - name: pieces_d15_v40
    kind: pieces
    condition: d15_v40
    expected: [4, 5]
    source: "For impact velocity 40 m/s, the particles break into 4-5 parts."
  - name: pieces_d15_v50
    kind: pieces
    condition: d15_v50
    expected: [7, 8]
    source: "For impact velocity 50 m/s, the particles break into 7-8 parts, similar to the simulation."
  - name: pieces_d14_v45
    kind: pieces
    condition: d14_v45
    expected: [4, 5]
    source: "In the experiment, for the 14 mm material particle size, the material breaks into 4-5 parts, similar to the simulation results."
  - name: mass_mostly_4.75_13.2_v
    kind: mass_share_between
    conditions: [d15_v20, d15_v30, d15_v40, d15_v50]
    range_mm: [4.75, 13.2]
    expected: [0.5, 1.0]
    source: "The particles with particle size 4.75-13.2 mm accounts for the majority; fewer particles are <2.36 mm or >13.2 mm in diameter."
  - name: mass_mostly_4.75_13.2_d
    kind: mass_share_between
    conditions: [d10_v45, d14_v45, d18_v45, d22_v45]
    range_mm: [4.75, 13.2]
    expected: [0.5, 1.0]
    source: "At impact velocity 45 m/s, particle size 4.75-13.2 mm accounts for most material, and fewer particles have diameters >13.2 mm or <2.36 mm."
  - name: crushing_ratio_rises_with_velocity
    kind: increasing_linear
    observable: crushing_ratio
    conditions: [d15_v20, d15_v30, d15_v40, d15_v50]
    x: [20, 30, 40, 50]
    min_r2: 0.9
    source: "When the particle size is 15 mm, an approximate linear relationship exists on impact velocity and crushing ratio."
  - name: sand_ratio_rises_with_velocity
    kind: increasing_linear
    observable: sand_ratio
    conditions: [d15_v20, d15_v30, d15_v40, d15_v50]
    x: [20, 30, 40, 50]
    min_r2: 0.9
    source: "With increasing impact velocity, the real crushing ratio and sand forming ratio increases proportionally."
  - name: largest_crushing_ratio_at_18mm
    kind: argmax
    observable: crushing_ratio
    conditions: [d10_v45, d14_v45, d18_v45, d22_v45]
    expected: d18_v45
    source: "For a constant impact velocity, the particle size of 18 mm results in the maximum crushing ratio."
  - name: sand_ratio_falls_with_size
    kind: decreasing
    observable: sand_ratio
    conditions: [d10_v45, d14_v45, d18_v45, d22_v45]
    source: "For constant unit impact crushing energy, there is an approximate inverse relation between sand formation rate and particle size."
conditions:
  - {name: d15_v20, diameter_m: 0.015, speed_m_s: 20, pieces: {mean: 2.0, std: 0.289, n: 1}, mass_share: {range_mm: [4.75, 13.2], mean: 0.75, std: 0.144, n: 1}}
  - {name: d15_v30, diameter_m: 0.015, speed_m_s: 30, pieces: {mean: 3.5, std: 0.577, n: 1}, mass_share: {range_mm: [4.75, 13.2], mean: 0.75, std: 0.144, n: 1}}
  - {name: d15_v40, diameter_m: 0.015, speed_m_s: 40, pieces: {mean: 4.5, std: 0.577, n: 1}, mass_share: {range_mm: [4.75, 13.2], mean: 0.75, std: 0.144, n: 1}}
  - {name: d15_v50, diameter_m: 0.015, speed_m_s: 50, pieces: {mean: 7.5, std: 0.577, n: 1}, mass_share: {range_mm: [4.75, 13.2], mean: 0.75, std: 0.144, n: 1}}
  - {name: d10_v45, diameter_m: 0.010, speed_m_s: 45, mass_share: {range_mm: [4.75, 13.2], mean: 0.75, std: 0.144, n: 1}}
  - {name: d14_v45, diameter_m: 0.014, speed_m_s: 45, pieces: {mean: 4.5, std: 0.577, n: 1}, mass_share: {range_mm: [4.75, 13.2], mean: 0.75, std: 0.144, n: 1}}
  - {name: d18_v45, diameter_m: 0.018, speed_m_s: 45, mass_share: {range_mm: [4.75, 13.2], mean: 0.75, std: 0.144, n: 1}}
  - {name: d22_v45, diameter_m: 0.022, speed_m_s: 45, mass_share: {range_mm: [4.75, 13.2], mean: 0.75, std: 0.144, n: 1}}
