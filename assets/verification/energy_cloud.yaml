# Verification: an undamped (e = 1), frictionless cloud of spheres in a closed box of six planes,
# no gravity, conserves kinetic + Hertz elastic energy (tested to 1e-4 relative over 1e5 steps).
schema: 1
name: energy_cloud
seed: 7
materials:
  grain: {young_modulus_pa: 1.0e8, poisson_ratio: 0.25, density_kg_m3: 2650}
  wall:  {young_modulus_pa: 2.0e11, poisson_ratio: 0.30, density_kg_m3: 7800}
pairs:
  - {materials: [grain, grain], restitution: 1.0, static_friction: 0.0}
  - {materials: [grain, wall],  restitution: 1.0, static_friction: 0.0}
gravity_m_s2: [0, 0, 0]
time:
  duration_s: 0.05
  steps_per_contact: 100
clouds:
  - {count: 60, box_min_m: [0, 0, 0], box_max_m: [0.03, 0.03, 0.03], radius_m: [0.0015, 0.0025], speed_m_s: 2.0, material: grain}
walls:
  - {type: plane, point_m: [0, 0, 0],    normal: [0, 0, 1],  material: wall}
  - {type: plane, point_m: [0, 0, 0.03], normal: [0, 0, -1], material: wall}
  - {type: plane, point_m: [0, 0, 0],    normal: [0, 1, 0],  material: wall}
  - {type: plane, point_m: [0, 0.03, 0], normal: [0, -1, 0], material: wall}
  - {type: plane, point_m: [0, 0, 0],    normal: [1, 0, 0],  material: wall}
  - {type: plane, point_m: [0.03, 0, 0], normal: [-1, 0, 0], material: wall}
output:
  energy_samples: 1000
