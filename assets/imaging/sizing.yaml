%YAML:1.0
---
# Sizing parameters of `crushlab size` (OpenCV FileStorage YAML). See imaging/include/crushlab/imaging/sizing.hpp.
# threshold: otsu | adaptive | fixed, on the difference to the background frame (or the image itself).
threshold: otsu
fixed_threshold: 40.0      # DN (8-bit scale), for "fixed"
adaptive_block_px: 51      # odd, for "adaptive"
adaptive_offset: -10.0     # DN, for "adaptive"
polarity: auto             # without a background frame: auto (the border shows the background) | bright | dark objects
background_radius_px: 0    # > 0: uneven light removed first by a top-hat with a disc of this radius (px), larger than any object
open_radius_px: 1          # morphological opening against noise specks (0 = none)
close_radius_px: 0         # morphological closing before hole filling: mends broken outlines (0 = none)
min_area_px: 6             # smaller blobs are noise, not fragments
speck_area_rel: 0.05       # blobs under this share of the median blob's area are specks (shadows, dust), not objects;
                           # 0 = off. OpenCV's smarties.png: 16 -> 14 (its two shadow specks, 49 and 72 px beside
                           # candies of ~2,200); any value in 0.035-0.3 gives 14. The lab chain (lab_chain.yaml) keeps 0.
fill_holes: auto           # auto: holes filled but those showing the background (>= min_area_px, mean under half the
                           # threshold, Otsu's for adaptive: gaps ringed by touching fragments) | all (ImageJ's "include holes") | none
seam_radius_px: auto       # dark seams between stones pressed together cut (after hole filling) where the black top-hat
                           # (closing with a disc of this radius, px, minus the image) exceeds seam_depth_dn; 0 = no cut;
                           # auto: 2 px where the objects fill the image border (over half the border band on their side
                           # of Otsu's level: a packed scene, no ground between them), else no cut (size.json: seams)
seam_depth_dn: auto        # DN; auto: half the objects' contrast over their gaps (the means of Otsu's two classes)
split_touching: 1          # watershed split of touching fragments, on the distance transform of each blob
split_method: merge        # merge: h-maxima markers, then regions merged whose pass is wider than split_merge_ratio of the narrower
                           # dynamic: h-maxima markers, no merging | level: markers above split_level x the blob's peak
split_dynamic_px: 1.0      # merge, dynamic: markers are the distance transform's domes rising at least this (px) above their pass
split_merge_ratio: 0.65    # merge: two regions are one object while pass width / narrower region's width > this
split_edge_ratio: 1.5      # merge: but never across a boundary whose mean gradient exceeds this x the blob's median
                           # gradient (pieces meeting on an edge, in two shades); 0 = off (the rule before it)
split_level: 0.4           # level: markers where the distance transform exceeds this share of the blob's peak
# sieve_mm: [26.5, 19.0, ...]  apertures (mm, largest first) of psd.csv; absent: the paper's series 26.5 ... 0.075 mm
# Shape model (our choice, not measured here): a fragment rests on its largest face, so the view shows
# a x b (b = Feret min); its thickness is c = thickness_ratio x b (crushed rock: c/b about 0.6-0.8).
thickness_ratio: 0.7
density_kg_m3: 2650.0      # limestone, the paper's Table 1
