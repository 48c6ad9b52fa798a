%YAML:1.0
---
# Sizing parameters for a real photo of touching stones: scikit-image's gravel.png (512 x 512 px, grey
# angular gravel filling the frame, lit from above: bright faces, shadowed gaps). Objects fill the border,
# so polarity is given (auto guesses the same, with a warning). The local threshold keeps the darker, shaded stones; the seams between stones
# pressed together are cut where the black top-hat (closing with a disc of radius 3 px, minus the image) exceeds
# 30 DN; pieces under 40 px are slivers of stones seen in the gaps. Checked against a manual count
# (tests/imaging/gravel_count/README.md): 896 found, 925 counted.
polarity: bright
threshold: adaptive
adaptive_block_px: 61
adaptive_offset: 10
seam_radius_px: 3
seam_depth_dn: 30
min_area_px: 40
