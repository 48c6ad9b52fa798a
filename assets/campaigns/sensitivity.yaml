# Sensitivity of the faithful model to the choices the paper leaves open (docs/model_and_campaign.md, "What moves it: the open choices' effect").
# 15 mm at 40 m/s unless named; each condition changes one thing from assets/scenarios/impact.yaml.
schema: 1
name: sensitivity
scenario: ../scenarios/impact.yaml
repeats: 2
seed_base: 1000
conditions:
  - {name: base_v40, set: {}}
  - {name: base_v20, set: {impact.speed_m_s: 20}}
  - {name: base_v10, set: {impact.speed_m_s: 10}}
  - {name: contact_radius_1.02, set: {cohesive_particle.contact_radius_factor: 1.02}}
  - {name: contact_radius_1.10, set: {cohesive_particle.contact_radius_factor: 1.1}}
  - {name: no_weak_cracks, set: {bond_classes.crack.normal_strength_pa: 6000000.0, bond_classes.crack.shear_strength_pa: 3000000.0}}
  - {name: no_defects, set: {cohesive_particle.defect_fraction: 0.0}}
  - {name: defects_0.3, set: {cohesive_particle.defect_fraction: 0.3}}
  - {name: compression_ignored, set: {bond_classes.red_dark_green.compression_relieves: false, bond_classes.blue_light_green.compression_relieves: false, bond_classes.green_brown.compression_relieves: false, bond_classes.pink_black.compression_relieves: false, bond_classes.crack.compression_relieves: false}}
  - {name: disc_radius_0.3mm, set: {bond_classes.red_dark_green.disc_radius_m: 0.0003, bond_classes.blue_light_green.disc_radius_m: 0.0003, bond_classes.green_brown.disc_radius_m: 0.0003, bond_classes.pink_black.disc_radius_m: 0.0003, bond_classes.crack.disc_radius_m: 0.0003}}
  - {name: strength_x3, set: {bond_classes.red_dark_green.normal_strength_pa: 24000000.0, bond_classes.blue_light_green.normal_strength_pa: 21000000.0, bond_classes.green_brown.normal_strength_pa: 21000000.0, bond_classes.pink_black.normal_strength_pa: 18000000.0, bond_classes.crack.normal_strength_pa: 9000000.0, bond_classes.red_dark_green.shear_strength_pa: 12000000.0, bond_classes.blue_light_green.shear_strength_pa: 10500000.0, bond_classes.green_brown.shear_strength_pa: 10500000.0, bond_classes.pink_black.shear_strength_pa: 9000000.0, bond_classes.crack.shear_strength_pa: 4500000.0}}
  - {name: sub_radius_0.4mm, set: {cohesive_particle.sub_radii_m: [4.0e-4, 3.33e-4]}}
