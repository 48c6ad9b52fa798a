%YAML:1.0
---
# Sizing parameters for a real photo with uneven light: scikit-image's coins.png (Greek coins on a
# grey background, lit from one side). The top-hat (background_radius_px, larger than a coin) removes
# the light gradient, closing mends outlines broken by the coins' dark relief before holes are filled.
threshold: otsu
background_radius_px: 30
open_radius_px: 1
close_radius_px: 3
min_area_px: 100
split_touching: 1
