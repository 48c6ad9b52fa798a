# The paper's impact experiment (sec. 2.3-3.1): a cohesive limestone sphere shot at the steel plate.
# Defaults: D = 15 mm at 40 m/s. Change them with
#   --set cohesive_particle.diameter_m=0.022 --set impact.speed_m_s=45
# Materials: Table 1; contacts: Table 2; bond classes: Table 3. Values marked "our choice" are not in
# the paper (see docs/model_and_campaign.md, "Open choices" and "What moves it: the open choices' effect").
schema: 1
name: impact
seed: 1
materials:
  limestone: {shear_modulus_pa: 2.09e8, poisson_ratio: 0.25, density_kg_m3: 2650}   # Table 1
  steel:     {shear_modulus_pa: 7.0e10, poisson_ratio: 0.30, density_kg_m3: 7800}   # Table 1
pairs:                                                                             # Table 2
  - {materials: [limestone, limestone], restitution: 0.208, static_friction: 0.77, rolling_friction: 0.10}
  - {materials: [limestone, steel],     restitution: 0.557, static_friction: 0.61, rolling_friction: 0.07}
bond_classes:                                                                      # Table 3
  red_dark_green:   {normal_stiffness_n_m3: 6.0e11, shear_stiffness_n_m3: 3.0e11, normal_strength_pa: 8.0e6, shear_strength_pa: 4.0e6, disc_radius_m: 6.0e-4}
  blue_light_green: {normal_stiffness_n_m3: 6.0e11, shear_stiffness_n_m3: 3.0e11, normal_strength_pa: 7.0e6, shear_strength_pa: 3.5e6, disc_radius_m: 6.0e-4}
  green_brown:      {normal_stiffness_n_m3: 6.0e11, shear_stiffness_n_m3: 3.0e11, normal_strength_pa: 7.0e6, shear_strength_pa: 3.5e6, disc_radius_m: 6.0e-4}
  pink_black:       {normal_stiffness_n_m3: 6.0e11, shear_stiffness_n_m3: 3.0e11, normal_strength_pa: 6.0e6, shear_strength_pa: 3.0e6, disc_radius_m: 6.0e-4}
  crack:            {normal_stiffness_n_m3: 6.0e11, shear_stiffness_n_m3: 3.0e11, normal_strength_pa: 3.0e6, shear_strength_pa: 1.5e6, disc_radius_m: 6.0e-4}  # our choice: half the weakest class
cohesive_particle:
  diameter_m: 0.015
  material: limestone            # bulk density 2650 kg/m^3: sub-sphere density is scaled to it
  sub_radii_m: [6.0e-4, 5.0e-4]  # the two particle types of each part (large, small)
  solid_fraction: 0.615          # packing target; the reached value is reported
  contact_radius_factor: 1.05    # our choice: bonds between sub-spheres closer than 1.05 (r_a + r_b)
  part_classes: [red_dark_green, blue_light_green, green_brown, pink_black]
  crack_class: crack
  defect_fraction: 0.1           # our choice: 10 % of bonds inside parts take a weaker class
impact:
  speed_m_s: 40
  gap_m: 5.0e-5                  # from the lowest sub-sphere to the plate
  direction: [0, 0, -1]
  target_m: [0, 0, 0]            # centre of the plate's top face
settle:
  quiet_time_s: 2.0e-4           # settled when no bond has broken for this long
  check_every_s: 2.0e-5
gravity_m_s2: [0, 0, -9.81]
time:
  duration_s: 3.0e-3             # the longest a run may take; it ends earlier once settled
  bond_safety_factor: 0.5        # the step at half the bonded network's true bound (Lanczos) where it binds, not
                                 # 0.2 x the per-sphere bound: the impact converged in the step (docs/performance.md)
walls:
  - {type: mesh, name: plate, file: ../meshes/plate.obj, scale: 0.001, material: steel}
output:
  energy_samples: 200
