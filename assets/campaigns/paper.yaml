# The paper's campaign (sec. 3.1-3.2): 15 mm at 20, 30, 40, 50 m/s, and 10, 14, 18, 22 mm at 45 m/s,
# 10 repeats each (seeds seed_base + repeat). Each condition is the impact scenario with overrides.
schema: 1
name: paper
scenario: ../scenarios/impact.yaml
measured: ../measured/paper.yaml
repeats: 10
seed_base: 1000
conditions:
  - {name: d15_v20, set: {cohesive_particle.diameter_m: 0.015, impact.speed_m_s: 20}}
  - {name: d15_v30, set: {cohesive_particle.diameter_m: 0.015, impact.speed_m_s: 30}}
  - {name: d15_v40, set: {cohesive_particle.diameter_m: 0.015, impact.speed_m_s: 40}}
  - {name: d15_v50, set: {cohesive_particle.diameter_m: 0.015, impact.speed_m_s: 50}}
  - {name: d10_v45, set: {cohesive_particle.diameter_m: 0.010, impact.speed_m_s: 45}}
  - {name: d14_v45, set: {cohesive_particle.diameter_m: 0.014, impact.speed_m_s: 45}}
  - {name: d18_v45, set: {cohesive_particle.diameter_m: 0.018, impact.speed_m_s: 45}}
  - {name: d22_v45, set: {cohesive_particle.diameter_m: 0.022, impact.speed_m_s: 45}}
plots:
  - {name: ratios_velocity, x: impact_speed_m_s, conditions: [d15_v20, d15_v30, d15_v40, d15_v50]}
  - {name: ratios_size, x: diameter_m, conditions: [d10_v45, d14_v45, d18_v45, d22_v45]}
