#pragma once
// Fragment sizing, as a video size-detection system does: background subtraction against a reference
// frame (or the image itself when there is none), a threshold (Otsu 1979, adaptive or fixed),
// morphological opening and hole filling (holes that show the background kept), optional cuts along
// dark seams, connected components, a watershed split of touching fragments (Beucher & Meyer 1993;
// markers from the distance transform, split_touching.hpp), then per fragment the
// descriptors ImageJ's Analyze Particles reports, defined as ImageJ 1.53 defines them (Ferreira &
// Rasband, ImageJ User Guide, "Set Measurements"; checked against ImageJ's own tables on five shapes,
// tests/imaging/imagej/): Area (pixel count), Perim. (the traced outline along pixel edges less
// 2 - sqrt 2 per cut corner: imagej_outline.hpp), Major/Minor/Angle (the ellipse of the pixels' second
// moments scaled to the particle's area), Feret, FeretAngle, MinFeret (calipers over the convex hull
// of the pixel squares), Circ. 4 pi A / P^2, AR Major/Minor, Round 4 A / (pi Major^2), Solidity
// A / hull; plus the equivalent circle diameter. Holes are filled first (ImageJ's "include holes"),
// but for those that show the background (fill_holes: auto).
// Sieve size and mass follow from a shape model: a fragment
// rests on its largest face, so the view shows its a x b outline with b = Feret min; its thickness is
// c = thickness_ratio x b; sieve size sqrt((b^2 + c^2) / 2) as in sim/ (fragments.hpp); volume of the
// ellipsoid with that outline, V = 2/3 A c.
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "crushlab/imaging/camera_model.hpp"

namespace crushlab::imaging {

struct SizingParams {
  std::string threshold = "otsu";   // otsu | adaptive | fixed
  double fixed_threshold = 40.0;    // DN (8-bit), for "fixed"
  int adaptive_block_px = 51;       // for "adaptive"
  double adaptive_offset = -10.0;   // DN, for "adaptive"
  std::string polarity = "auto";    // without a background frame: auto (from the border, polarity.hpp) | bright | dark objects
  int background_radius_px = 0;     // > 0: uneven light removed first by a top-hat (image minus its
                                    // opening with a disc of this radius, larger than any object),
                                    // the morphological form of ImageJ's rolling-ball background
  int open_radius_px = 1;           // morphological opening (0 = none)
  int close_radius_px = 0;          // morphological closing before hole filling: mends broken outlines (0 = none)
  int min_area_px = 6;              // smaller blobs are noise: not fragments
  double speck_area_rel = 0.0;      // > 0: blobs under this share of the median blob's area (of those >= min_area_px)
                                    // are specks — shadows, dust — not objects; 0 = off
  // Dark seams between objects pressed together cut from the mask after hole filling: pixels whose
  // black top-hat (closing with a disc of seam_radius_px, minus the image) exceeds seam_depth_dn (DN).
  // kSeamAuto (`auto` in a file, the default): the radius kPackedSeamRadiusPx where the objects fill
  // the image border — a packed scene, over half the border band (polarity.hpp) on the objects' side
  // of Otsu's level: stones pressed together with no ground between them — else no cut; the depth
  // half the contrast of the objects over their gaps (the means of Otsu's two classes). 0 = no cut.
  static constexpr int kSeamAuto = -1;
  static constexpr int kPackedSeamRadiusPx = 2;  // a 5 px disc: seams up to 4 px wide (1-2 px between stones)
  int seam_radius_px = kSeamAuto;
  double seam_depth_dn = kSeamAuto;
  std::string fill_holes = "auto";  // auto: holes filled but those showing the background (>= min_area_px, mean
                                    // under half the threshold, Otsu's for adaptive: gaps ringed by touching fragments) | all | none
  bool split_touching = true;       // split touching objects (imaging/src/split_touching.hpp)
  std::string split_method = "merge";  // merge | dynamic | level: the markers of the distance-map watershed
  double split_level = 0.4;         // level: markers where the distance map exceeds this share of the blob's peak
  double split_dynamic_px = 1.0;    // dynamic, merge: markers are the h-maxima of the distance map with this
                                    // dynamic (px): domes standing that high above their saddles
  double split_merge_ratio = 0.65;  // merge: adjacent regions are one object while the pass between them
                                    // (saddle of the distance map) exceeds this share of the lower peak
  double split_edge_ratio = 1.5;    // merge: > 0: never across a boundary whose mean gradient is above this
                                    // x the blob's median gradient (pieces meeting on an edge); 0 = off
  double thickness_ratio = 0.7;     // c / b of resting fragments (our choice: crushed-rock flakiness ~0.6-0.8)
  double density_kg_m3 = 2650.0;    // limestone (paper Table 1)
  std::vector<double> sieve_mm;     // empty: the paper's series (core/sieve_series.hpp)
};
// Sizing parameters from a FileStorage YAML file (keys as above); missing keys keep their defaults.
SizingParams load_sizing_params(const std::filesystem::path& file);

struct Particle {
  int id = 0;                       // 1.. in raster order of the first pixel (as ImageJ numbers particles)
  double area_px = 0.0;
  cv::Point2d centroid_px;
  cv::Rect bbox;
  bool touches_edge = false;        // cut by the image border: its size is a lower bound
  double area_mm2 = 0.0, perimeter_mm = 0.0, ecd_mm = 0.0;
  double feret_max_mm = 0.0, feret_min_mm = 0.0, feret_angle_deg = 0.0;
  double major_mm = 0.0, minor_mm = 0.0, ellipse_angle_deg = 0.0;
  double circularity = 0.0, solidity = 0.0, roundness = 0.0, aspect_ratio = 0.0;
  double sieve_mm = 0.0, volume_mm3 = 0.0, mass_kg = 0.0;
  std::vector<cv::Point> contour;   // outer boundary (pixels)
};

struct SizingResult {
  std::vector<Particle> particles;
  cv::Mat labels;                   // CV_32S, particle id per pixel, 0 = background
  double threshold_dn = 0.0;        // the threshold used (on the difference image)
  std::string no_object;            // non-empty: why the image holds no object (uniform, no contrast above the noise)
  std::string polarity;             // how the objects were told from the background (and why, for auto)
  std::string seams;                // how dark seams were cut (seam_radius_px auto: why, or why not)
  std::string warning;              // non-empty: the largest blob looks like the background, or polarity auto
                                    // had to guess (the objects fill the border); "; " between the two
};

// image: 8- or 16-bit, grey or colour; background: the same scene without fragments, or empty.
SizingResult size_particles(const cv::Mat& image, const cv::Mat& background, const PlaneScale& scale, const SizingParams& p);

// Mass-weighted size distribution on a sieve series (largest first, then the pan).
struct Psd {
  std::vector<double> sieve_mm;                       // apertures, then 0 for the pan
  std::vector<double> retained_kg, retained_fraction, cumulative_passing;
  double detected_kg = 0.0, undetected_kg = 0.0;      // undetected: feed mass not seen (below resolution)
  double total_kg = 0.0;                              // feed mass, or the detected mass when unknown
};
Psd particle_psd(const std::vector<Particle>& particles, const std::vector<double>& sieve_mm, double feed_mass_kg = 0.0);
// Agreement of two distributions on the same classes: 1 - 1/2 sum |w1 - w2| (1 = identical).
double psd_agreement(const std::vector<double>& w1, const std::vector<double>& w2);

// The detections drawn on the image (8-bit colour, overlay.cpp): each particle filled half-transparent
// in its own colour (hues by id, the golden angle apart) and outlined, its id (and sieve size where it
// is large enough) written at a size read at 100 % on the image, dark-edged on any background, where it
// fits the particle and clears the ids already written (largest particles first).
cv::Mat draw_overlay(const cv::Mat& image, const SizingResult& r);
// The same at most `long_side_px` on its long side (INTER_AREA), for large photos.
cv::Mat overlay_preview(const cv::Mat& overlay, int long_side_px = 1600);
// The particle ids as a label image (0 = background; ImageJ's "Count Masks", Fiji's label images):
// 16-bit up to 65,535 particles (PNG), else 32-bit float, exact to 2^24 (TIFF).
cv::Mat label_image(const SizingResult& r);

}  // namespace crushlab::imaging
