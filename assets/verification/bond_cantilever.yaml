# Verification: a cantilever of 11 bonded spheres (r = 1 mm, spacing 2.001 mm, R_B = 1 mm), clamped
# at sphere 0 (fixed), loaded at the tip by 0.1 N ramped over 40 ms, deflects as an Euler-Bernoulli beam:
# d = F L^3 / (3 E I) with E I = S_n (pi R_B^4 / 4) L_b per bond (bond rotation = M / (S_n I)).
schema: 1
name: bond_cantilever
materials:
  limestone: {shear_modulus_pa: 2.09e8, poisson_ratio: 0.25, density_kg_m3: 2650}
pairs:
  - {materials: [limestone, limestone], restitution: 0.5, static_friction: 0.5}
gravity_m_s2: [0, 0, 0]
bond_classes:
  stiff: {normal_stiffness_n_m3: 6.0e11, shear_stiffness_n_m3: 3.0e11, normal_strength_pa: 1.0e12, shear_strength_pa: 1.0e12, disc_radius_m: 1.0e-3}
time:
  duration_s: 0.05
spheres:
  - {position_m: [0, 0, 0], radius_m: 1.0e-3, material: limestone, fixed: true}
  - {position_m: [0.002001, 0, 0], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.004002, 0, 0], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.006003, 0, 0], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.008004, 0, 0], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.010005, 0, 0], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.012006, 0, 0], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.014007, 0, 0], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.016008, 0, 0], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.018009, 0, 0], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.02001, 0, 0], radius_m: 1.0e-3, material: limestone, force_n: [0, 0, -0.1], force_ramp_s: 0.04}
bond_pairs:
  - {contact_radius_factor: 1.01, class: stiff}
