%YAML:1.0
---
# The lab's high-speed camera (paper sec. 2.4), a CMOS camera with a 100 mm macro lens (MACRO100F2.8D)
# filming the impact through the chamber's window from the side, at up to 10,000 frames/s.
# OpenCV FileStorage YAML, so any OpenCV program reads it. Pose in the scenario's frame (m), where
# the plate's top face is z = 0 and the particle flies along -z. 20 um pixels give a 61 mm field of
# view at the 0.3 m working distance. Distortion follows OpenCV's model (k1, k2, p1, p2, k3).
# Exposure: blur_samples renders over exposure_s (motion blur). Sensor: monochrome, bits (8/10/12),
# full_well_e and read_noise_e (electrons), vignetting (fall-off at the corner), seeded noise.
# The lamp (the lab's 1000 W carbon lamp, the only strong light): lamp_direction, lamp_intensity.
image_width: 1024
image_height: 1024
focal_length_m: 0.1
pixel_pitch_m: 2.0e-5
eye_m: [ 0.0, -0.3, 0.02 ]
target_m: [ 0.0, 0.0, 0.02 ]
up: [ 0.0, 0.0, 1.0 ]
fps: 10000.0
exposure_s: 1.0e-5
distortion_coefficients: [ 0.0, 0.0, 0.0, 0.0, 0.0 ]
blur_samples: 8
monochrome: 1
bits: 8
full_well_e: 20000.0
read_noise_e: 10.0
vignetting: 0.2
noise: 1
noise_seed: 1
lamp_direction: [ -0.3, -1.0, 0.6 ]
lamp_intensity: 1.1
ambient: 0.12
# The chamber's scenery (back wall, floor, plate mount, window frame), meshes with materials (OBJ + MTL)
# read through assimp, in mm; relative to this file.
scenery_file: "../meshes/chamber.obj"
scenery_scale: 1.0e-3
