# Verification: a sphere hitting the triangle-mesh impact plate on a face, on a shared edge and on a
# vertex shared by eight (or six) triangles gives the analytic plane's response, with one contact point.
# Elastic (e = 1), frictionless, no gravity; tests move the sphere with --set spheres.0.position_m=[x, y, z].
schema: 1
name: mesh_plate
materials:
  limestone: {shear_modulus_pa: 2.09e8, poisson_ratio: 0.25, density_kg_m3: 2650}
  steel:     {shear_modulus_pa: 7.0e10, poisson_ratio: 0.30, density_kg_m3: 7800}
pairs:
  - {materials: [limestone, steel], restitution: 1.0, static_friction: 0.0}
  - {materials: [limestone, limestone], restitution: 1.0, static_friction: 0.0}
gravity_m_s2: [0, 0, 0]
time:
  duration_s: 3.0e-4
  steps_per_contact: 200
spheres:
  - {position_m: [0.008, 0.016, 0.00501], velocity_m_s: [0, 0, -5], radius_m: 0.005, material: limestone}
walls:
  - {type: mesh, name: plate, file: ../meshes/plate.obj, scale: 0.001, material: steel}
probes:
  - {name: impact, sphere: 0, wall: 0}
