# Verification: two bonded spheres oscillate axially at omega = sqrt(S_n A / m*) (parallel bond,
# Potyondy & Cundall 2004). r = 1 mm, R_B = 1 mm, S_n = 6e11 N/m^3; 1 um gap, so Hertz never acts.
schema: 1
name: bond_oscillation
materials:
  limestone: {shear_modulus_pa: 2.09e8, poisson_ratio: 0.25, density_kg_m3: 2650}
pairs:
  - {materials: [limestone, limestone], restitution: 0.5, static_friction: 0.5}
gravity_m_s2: [0, 0, 0]
bond_classes:
  stiff: {normal_stiffness_n_m3: 6.0e11, shear_stiffness_n_m3: 3.0e11, normal_strength_pa: 1.0e12, shear_strength_pa: 1.0e12, disc_radius_m: 1.0e-3}
time:
  duration_s: 1.0e-4
  safety_factor: 0.05
spheres:
  - {position_m: [0, 0, 0], velocity_m_s: [0.01, 0, 0], radius_m: 1.0e-3, material: limestone}
  - {position_m: [2.001e-3, 0, 0], velocity_m_s: [-0.01, 0, 0], radius_m: 1.0e-3, material: limestone}
bonds:
  - {spheres: [0, 1], class: stiff}
