%YAML:1.0
---
# The size-detection settings of the lab chain that the loop models (crushlab loop, synth-lab, the
# identification cases): the built-in defaults (imaging/include/crushlab/imaging/sizing.hpp), with no
# key changed. Kept apart from sizing.yaml (the defaults of `crushlab size` for any photo) so that the
# measured files made through this chain (tests/loop/identify_fixtures/) stay read as they were made
# when the real-photo defaults move. Change a key here only together with regenerating those files
# (scripts/regenerate_fixtures.sh). The seam cut is set off: the built-in default became `auto` (cut
# where the objects fill the image border) after those files were made; off is what they were made with.
min_area_px: 6
seam_radius_px: 0
