# Verification: an undamped chain of 10 bonded spheres with random velocities and spins (no contacts,
# no gravity) conserves kinetic + bond strain energy.
schema: 1
name: bond_chain_energy
materials:
  limestone: {shear_modulus_pa: 2.09e8, poisson_ratio: 0.25, density_kg_m3: 2650}
pairs:
  - {materials: [limestone, limestone], restitution: 0.5, static_friction: 0.5}
gravity_m_s2: [0, 0, 0]
bond_classes:
  stiff: {normal_stiffness_n_m3: 6.0e11, shear_stiffness_n_m3: 3.0e11, normal_strength_pa: 1.0e12, shear_strength_pa: 1.0e12, disc_radius_m: 1.0e-3}
time:
  duration_s: 1.0e-2
  safety_factor: 0.1
spheres:
  - {position_m: [0, 0, 0], velocity_m_s: [-0.0105, 0.0018, -0.0052], angular_velocity_rad_s: [4.157, 5.029, -17.379], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.002001, 0, 0], velocity_m_s: [-0.0195, 0.0135, -0.0096], angular_velocity_rad_s: [-10.627, 19.826, -1.189], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.004002, 0, 0], velocity_m_s: [0.0135, -0.0009, 0.0056], angular_velocity_rad_s: [-13.975, 5.394, 14.722], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.006003, 0, 0], velocity_m_s: [0.0009, 0.0097, 0.0069], angular_velocity_rad_s: [-17.439, 10.329, 3.644], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.008004, 0, 0], velocity_m_s: [-0.0079, -0.0188, 0.0146], angular_velocity_rad_s: [-1.090, 8.753, 15.153], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.010005, 0, 0], velocity_m_s: [0.0086, 0.0168, -0.0042], angular_velocity_rad_s: [12.036, -2.215, 17.423], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.012006, 0, 0], velocity_m_s: [0.0152, -0.0161, -0.0146], angular_velocity_rad_s: [-11.321, 18.619, -2.554], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.014007, 0, 0], velocity_m_s: [0.0051, -0.0080, 0.0003], angular_velocity_rad_s: [-4.565, -5.964, 3.403], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.016008, 0, 0], velocity_m_s: [0.0034, 0.0162, 0.0073], angular_velocity_rad_s: [17.158, 14.256, 19.640], radius_m: 1.0e-3, material: limestone}
  - {position_m: [0.018009, 0, 0], velocity_m_s: [0.0069, -0.0135, 0.0144], angular_velocity_rad_s: [18.585, 16.188, 2.764], radius_m: 1.0e-3, material: limestone}
bond_pairs:
  - {contact_radius_factor: 1.01, class: stiff}
