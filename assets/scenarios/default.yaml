# The default scenario (README's main job; the benchmark case: docs/performance.md, "Unbonded throughput (the peers' case)"): 1,500 unbonded limestone
# spheres (r = 0.5-0.6 mm) filling a 15 mm ball, moving at 40 m/s onto the steel impact plate.
# Materials and contacts: the paper's Tables 1 and 2. Same case as LIGGGHTS' throughput run in
# ../shared/peers (there against a plane, here against the plate mesh).
schema: 1
name: ball_unbonded_40mps
seed: 1
materials:
  limestone: {shear_modulus_pa: 2.09e8, poisson_ratio: 0.25, density_kg_m3: 2650}   # Table 1
  steel:     {shear_modulus_pa: 7.0e10, poisson_ratio: 0.30, density_kg_m3: 7800}   # Table 1
pairs:                                                                             # Table 2
  - {materials: [limestone, limestone], restitution: 0.208, static_friction: 0.77, rolling_friction: 0.10}
  - {materials: [limestone, steel],     restitution: 0.557, static_friction: 0.61, rolling_friction: 0.07}
gravity_m_s2: [0, 0, -9.81]
time:
  duration_s: 5.0e-4
  step_s: 1.0e-7          # as the LIGGGHTS run; auto would pick from Rayleigh and Hertz times
neighbor:
  skin_m: 2.0e-4
sphere_files:
  - file: ../bench/pack_15mm_N1500.txt     # x y z r (m), ball centred at the origin
    material: limestone
    offset_m: [0, 0, 0.0075316]            # lowest surface 50 um above the plate
    velocity_m_s: [0, 0, -40]
walls:
  - type: mesh
    name: plate
    file: ../meshes/plate.obj               # mm, top face at z = 0
    scale: 0.001
    material: steel
initial_overlaps: allow   # the packing file's residual overlaps (3,932 pairs, up to 0.41 % of a radius)
output:
  energy_samples: 100
