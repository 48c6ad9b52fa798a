# Savonnieres limestone, measured, the SHPB tests in two rate bands (<= 110 /s and above) as two conditions, so
# that leaving one condition out predicts the faster tests from the slower ones (a rate law's own test; the
# runs are those of savonnieres.yaml: the same test files). Otherwise as savonnieres.yaml:
# Savonnieres limestone, measured (Rae et al. 2022, JGR Planets; the data in savonnieres_limestone/,
# copied unchanged from the published spreadsheets): the static UCS, E and nu and the split-Hopkinson
# strengths at each test's strain rate, as measured data for the loop
# (`crushlab loop --measured assets/measured/savonnieres.yaml --model assets/scenarios/savonnieres.yaml`).
# The tests are the model's: the 10 x 20 mm UCS cylinder and the 20 x 20 mm SHPB specimen of
# assets/material_tests/ at the loop's resolution, a new specimen per repeat.
schema: 2
name: savonnieres_limestone
material: savonnieres limestone
source: "Rae, Kenkmann, Padmanabha, Poelchau, Schaefer, Doerffler, Mueller 2022, Dynamic compressive strength and fragmentation in sedimentary and metasedimentary rocks, JGR Planets"
conditions:
  - name: savonnieres_static
    material_tests: {ucs: ../material_tests/ucs.yaml}
    ucs_mpa: [16.1, 17.9, 21.5, 14.4, 16.1, 19]   # strength.csv, the six UCS tests (strain rate 1e-5 /s)
    young_gpa: {mean: 11.5, std: 2.3, n: 6, source: "properties.csv: static, from the UCS tests"}
    poisson_ratio: {mean: 0.197, std: 0.05, n: 6, source: "properties.csv: static, from the UCS tests"}
  - name: savonnieres_shpb_to_110_s
    material_tests: {shpb: ../material_tests/shpb_loop.yaml}
    # Each test is one specimen: its gauges' spread (strength_sd_mpa) is not the rock's scatter. The
    # specimen-to-specimen scatter is taken as the six static tests' coefficient of variation,
    # 2.53 / 17.5 = 0.144; the SHPB strengths' own scatter about a log-linear trend in rate is 0.19
    # (4.5 MPa), so this is if anything narrow. The strain rate's spread enters through the data's trend.
    specimen_scatter_rel: 0.144
    dynamic_strength_mpa:   # strength.csv, the SHPB tests of this band (all failed)
      - {test: SaLi_SHPB_002_Ti25_20b_Al20b_0_001, strain_rate_s: 58.7, strain_rate_sd_s: 3.5, strength_mpa: 24.7, strength_sd_mpa: 0}
      - {test: SaLi_SHPB_003_Ti25_20b_Al16b_0_001, strain_rate_s: 84, strain_rate_sd_s: 8.4, strength_mpa: 19.5, strength_sd_mpa: 0.5}
      - {test: SaLi_SHPB_004_Ti25_25b_Al16b_0_001, strain_rate_s: 109.1, strain_rate_sd_s: 11.4, strength_mpa: 29.7, strength_sd_mpa: 1.3}
      - {test: SaLi_SHPB_006_Ti25_35b_Al12b_0_001, strain_rate_s: 68.8, strain_rate_sd_s: 11.2, strength_mpa: 27.7, strength_sd_mpa: 2.4}
      - {test: SaLi_SHPB_007_Ti25_35b_Al16b_0_001, strain_rate_s: 57.8, strain_rate_sd_s: 9.3, strength_mpa: 32.6, strength_sd_mpa: 4.8}
      - {test: SaLi_SHPB_009_Ti25_45b_Al12b_0_001, strain_rate_s: 78.8, strain_rate_sd_s: 22.6, strength_mpa: 32.6, strength_sd_mpa: 3.9}
  - name: savonnieres_shpb_above_110_s
    material_tests: {shpb: ../material_tests/shpb_loop.yaml}
    # Each test is one specimen: its gauges' spread (strength_sd_mpa) is not the rock's scatter. The
    # specimen-to-specimen scatter is taken as the six static tests' coefficient of variation,
    # 2.53 / 17.5 = 0.144; the SHPB strengths' own scatter about a log-linear trend in rate is 0.19
    # (4.5 MPa), so this is if anything narrow. The strain rate's spread enters through the data's trend.
    specimen_scatter_rel: 0.144
    dynamic_strength_mpa:   # strength.csv, the SHPB tests of this band (all failed)
      - {test: SaLi_SHPB_005_Ti25_30b_Al16b_0_001, strain_rate_s: 132.9, strain_rate_sd_s: 17.6, strength_mpa: 30.3, strength_sd_mpa: 3.6}
      - {test: SaLi_SHPB_008_Ti25_40b_Al12b_0_001, strain_rate_s: 141.8, strain_rate_sd_s: 24.4, strength_mpa: 37.7, strength_sd_mpa: 6}
      - {test: SaLi_SHPB_010_Ti25_50b_Al12b_0_001, strain_rate_s: 167.4, strain_rate_sd_s: 32.4, strength_mpa: 34.1, strength_sd_mpa: 4.1}
      - {test: SaLi_SHPB_011_Ti25_55b_Al12b_0_001, strain_rate_s: 166, strain_rate_sd_s: 53.3, strength_mpa: 35.4, strength_sd_mpa: 7.5}
      - {test: SaLi_SHPB_012_Ti25_60b_Al12b_0_001, strain_rate_s: 184.6, strain_rate_sd_s: 49.6, strength_mpa: 37.2, strength_sd_mpa: 6.9}
      - {test: SaLi_SHPB_014_Ti25_60b_Al12b_0_001, strain_rate_s: 345.5, strain_rate_sd_s: 83.2, strength_mpa: 35.2, strength_sd_mpa: 2.6}
