# Limestone's macro properties as measured data for the loop (`crushlab loop --measured paper.yaml
# --measured limestone.yaml`): the model's material in the virtual rock tests beside the impacts, so a
# candidate effect is held to the rock's strengths and not only to the paper's sentences.
# The paper reports none of its stone's strengths (Table 1 gives G = 0.209 GPa, nu = 0.25, 2650 kg/m3),
# so these are the ranges rock-mechanics handbooks tabulate for limestone (e.g. Goodman 1989,
# "Introduction to Rock Mechanics", 2nd ed., ch. 3 and 6; the tensile strength as the usual 10-20
# times below the UCS), each read as a uniform over the range (mean (lo + hi) / 2, std (hi - lo) /
# sqrt(12), n = 1): one statement, not a mean over known repeats. The tests are the model's: the
# 10 x 20 mm cylinder and the 20 x 10 mm disc of assets/material_tests/, at the loop's resolution,
# a new specimen per repeat.
schema: 2
name: limestone_handbook
material: limestone
conditions:
  - name: limestone_rock_tests
    material_tests: {ucs: ../material_tests/ucs.yaml, brazilian: ../material_tests/brazilian.yaml}
    ucs_mpa: {range: [30, 250], source: "limestone UCS 30-250 MPa (handbook range, e.g. Goodman 1989 ch. 3)"}
    strength_ratio: {range: [10, 20], source: "tensile strength 10-20 times below the UCS (UCS / BTS)"}
    young_gpa: {range: [10, 80], source: "limestone E 10-80 GPa (handbook range, e.g. Goodman 1989 ch. 6)"}
    poisson_ratio: {range: [0.2, 0.3], source: "limestone nu 0.2-0.3 (handbook range); the paper's Table 1: 0.25"}
