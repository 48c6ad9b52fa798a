# Verification: elastic Hertz head-on impact of two equal spheres (approach speed 0.2 m/s).
# R* = R/2, m* = m/2, E* = E/(2(1 - nu^2)); formulas as in hertz_sphere_plane.yaml.
schema: 1
name: hertz_sphere_sphere
materials:
  sphere: {young_modulus_pa: 4.8e10, poisson_ratio: 0.2, density_kg_m3: 2800}
pairs:
  - {materials: [sphere, sphere], restitution: 1.0, static_friction: 0.0}
gravity_m_s2: [0, 0, 0]
time:
  duration_s: 1.3e-3
  steps_per_contact: 200
spheres:
  - {position_m: [-0.100005, 0, 0], velocity_m_s: [0.1, 0, 0], radius_m: 0.1, material: sphere}
  - {position_m: [0.100005, 0, 0], velocity_m_s: [-0.1, 0, 0], radius_m: 0.1, material: sphere}
probes:
  - {name: impact, sphere: 0, other_sphere: 1}
