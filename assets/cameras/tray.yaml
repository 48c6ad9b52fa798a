%YAML:1.0
---
# The tray photo: collected fragments laid out apart on a flat, dark tray under a top-down camera
# and diffuse light, as a lab photographs collected material for video size-detection.
# OpenCV FileStorage YAML. The tray is the plane z = 0; the camera looks straight down with the
# image's top towards +y. fit_view: 1 raises the camera above the layout's centre until the layout
# (plus fit_margin on each side) fills the image, and camera.yaml in the output holds the pose used,
# so the scale at the tray (mm per pixel, also in tray.json) follows from it. fit_view: 0 keeps eye_m.
# tray_gap_m: space between neighbouring footprints (0 with --layout touching); tray_friction: Coulomb
# coefficient of the settle, fragment on tray. --layout scattered pours the fragments onto a disc and
# settles them together as rigid bodies: pour_coverage is their footprints' area over the disc's, in
# (0, 1]; fragment_friction the Coulomb coefficient fragment on fragment. Light: a broad lamp from above (lamp_direction, to the lamp) and a high
# ambient share, so shadows stay soft.
image_width: 1024
image_height: 1024
focal_length_m: 0.05
pixel_pitch_m: 5.5e-6
eye_m: [ 0.0, 0.0, 0.5 ]
target_m: [ 0.0, 0.0, 0.0 ]
up: [ 0.0, 1.0, 0.0 ]
fit_view: 1
fit_margin: 0.04
tray_gap_m: 1.0e-3
tray_friction: 0.6
fragment_friction: 0.6
pour_coverage: 0.5
tray_albedo: [ 0.05, 0.06, 0.08 ]
background: [ 0.05, 0.06, 0.08 ]
distortion_coefficients: [ 0.0, 0.0, 0.0, 0.0, 0.0 ]
fps: 1.0
exposure_s: 0.0
blur_samples: 1
monochrome: 0
bits: 8
full_well_e: 20000.0
read_noise_e: 8.0
vignetting: 0.1
noise: 1
noise_seed: 2
lamp_direction: [ 0.2, 0.3, 1.0 ]
lamp_intensity: 0.75
ambient: 0.4
