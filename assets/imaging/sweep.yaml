%YAML:1.0
---
# The grid of `crushlab validate-sizing RUN --sweep`: every combination is rendered and measured.
# exposure_s: the flight camera's exposure (motion blur; at most the frame interval, 100 us at 10,000 frames/s; the tray photo is static);
# read_noise_e: sensor read noise in electrons for both cameras (0: a noiseless sensor, no shot noise);
# resolution_px: square images, the same field of view (pixel pitch scaled).
exposure_s: [ 0.0, 1.0e-5, 3.0e-5, 1.0e-4 ]
read_noise_e: [ 0.0, 10.0, 100.0, 400.0 ]
resolution_px: [ 256, 512, 1024 ]
