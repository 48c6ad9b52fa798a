# Verification: oblique impact of a sphere on a plane (Thornton's analysis; Maw, Barber & Fawcett 1976),
# in the setting of Chung & Ooi 2011, test 6: an alumina sphere on an aluminium-alloy plane,
# mu = 0.092, here with e = 0.8. Stiff materials keep d/R below 1 %, so the rigid-body theory applies
# (with limestone at 5 m/s, d/R ~ 5 % and the contact lever arm R - d lowers the spin by that much).
# Speed 3.9 m/s at incidence theta from the plane's normal; the tests sweep theta = 5..85 degrees with
# --set spheres.0.velocity_m_s=[v sin(theta), 0, -v cos(theta)].
# Gross sliding: e_t = 1 - mu (1 + e) cot(theta), omega' = 2.5 mu (1 + e) v cos(theta) / R.
schema: 1
name: oblique_impact
materials:
  alumina:   {young_modulus_pa: 3.8e11, poisson_ratio: 0.23, density_kg_m3: 4000}
  aluminium: {young_modulus_pa: 7.0e10, poisson_ratio: 0.33, density_kg_m3: 2699}
pairs:
  - {materials: [alumina, aluminium], restitution: 0.8, static_friction: 0.092}
  - {materials: [alumina, alumina], restitution: 0.8, static_friction: 0.092}
gravity_m_s2: [0, 0, 0]
time:
  duration_s: 3.0e-5
  steps_per_contact: 400
spheres:
  - {position_m: [0, 0, 0.002501], velocity_m_s: [2.7577164, 0, -2.7577164], radius_m: 0.0025, material: alumina}
walls:
  - {type: plane, name: plane, point_m: [0, 0, 0], normal: [0, 0, 1], material: aluminium}
probes:
  - {name: impact, sphere: 0, wall: 0}
