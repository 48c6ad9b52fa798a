%YAML:1.0
---
# Sizing for a poured tray photographed under a lamp with cast shadows (render's default): the
# built-in defaults plus the dark-seam cut, which the shadow makes work — a piece lying on another
# throws a dark seam along the upper piece's outline. Chosen on three runs that are not reported
# (16 mm at 30 m/s, 18 mm at 45 m/s, 14 mm at 35 m/s seed 2; seam radius 2-4 px, depth 40-90 DN):
# the deepest recall with scattered precision >= 0.9 and touching precision >= 0.94 on all three.
# docs/sizing.md#scattered-trays gives what it does on the four reported runs and one more. Not the
# default (sizing.yaml): it cuts photos of embossed objects apart (scikit-image's
# coins.png: 28 -> 56) and costs precision on the slow 20 m/s impact's large pieces.
speck_area_rel: 0.05
seam_radius_px: 2
seam_depth_dn: 65
