# Verification: quasi-static pull of a bond with the paper's strongest class (Table 3: 8 / 4 MPa,
# R_B = 0.6 mm). Both spheres are fixed (kinematic); sphere 1 moves away at 1 cm/s, so the tensile
# stress S_n v t reaches sigma_c at t = sigma_c / (S_n v). Tests rerun it in shear with
# --set spheres.1.velocity_m_s=[0,0.01,0]: tau = S_t v t reaches tau_c at tau_c / (S_t v).
schema: 1
name: bond_break
materials:
  limestone: {shear_modulus_pa: 2.09e8, poisson_ratio: 0.25, density_kg_m3: 2650}
pairs:
  - {materials: [limestone, limestone], restitution: 0.5, static_friction: 0.5}
gravity_m_s2: [0, 0, 0]
bond_classes:
  red_dark_green: {normal_stiffness_n_m3: 6.0e11, shear_stiffness_n_m3: 3.0e11, normal_strength_pa: 8.0e6, shear_strength_pa: 4.0e6, disc_radius_m: 6.0e-4}
time:
  duration_s: 2.0e-3
spheres:
  - {position_m: [0, 0, 0], radius_m: 1.0e-3, material: limestone, fixed: true}
  - {position_m: [2.001e-3, 0, 0], velocity_m_s: [0.01, 0, 0], radius_m: 1.0e-3, material: limestone, fixed: true}
bonds:
  - {spheres: [0, 1], class: red_dark_green}
