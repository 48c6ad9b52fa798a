# The paper's particle itself crushed between two platens (Hiramatsu & Oka 1966:
# sigma = 2.8 F / (pi d^2)); crushlab material-test. The particle is the impact scenario's, built
# with this file's seed (its cracks and defects included).
schema: 1
name: platen
test: platen
seed: 1
material_from: ../scenarios/impact.yaml
loading:
  platen_speed_m_s: 0.05
  ramp_s: 2.0e-4
  gap_m: 1.0e-5
  stop_below_peak: 0.7
  max_strain: 0.1
  samples: 500
  quasi_static_check: true
platens: {file: ../meshes/plate.obj, scale: 0.001, material: steel}
