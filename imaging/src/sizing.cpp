#include "crushlab/imaging/sizing.hpp"

#include <fmt/format.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "crushlab/core/error.hpp"
#include "crushlab/core/settings_reader.hpp"
#include "crushlab/core/sieve_series.hpp"
#include "imagej_outline.hpp"
#include "polarity.hpp"
#include "split_touching.hpp"
#include "component_box.hpp"

namespace crushlab::imaging {

namespace {

// Fills the holes of `mask` (background the outside cannot reach, 4-connected as the dual of 8-connected
// objects). `auto` leaves open a hole that shows the background — at least min_area_px and its mean
// level in the object-bright image g8 under half the threshold — as between fragments that touch all
// round it; a hole of an object (a dark speck, a shaded face) lies just under the threshold instead.
// `all` fills every hole, as ImageJ's "include holes".
void fill_holes(cv::Mat& mask, const cv::Mat& g8, const std::string& rule, double level_dn, int min_area_px) {
  if (rule == "none") return;
  cv::Mat flood;
  cv::copyMakeBorder(mask, flood, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::floodFill(flood, cv::Point(0, 0), 255);
  const cv::Mat holes = ~flood(cv::Rect(1, 1, mask.cols, mask.rows));
  if (rule == "all") {
    mask |= holes;
    return;
  }
  if (cv::countNonZero(holes) == 0) return;
  cv::Mat ids, stats, centroids;
  const int n = cv::connectedComponentsWithStats(holes, ids, stats, centroids, 4, CV_32S);
  for (int h = 1; h < n; ++h) {  // each hole within its own box
    const cv::Rect box = component_box(stats, h);
    const cv::Mat inside = ids(box) == h;
    const int area_px = stats.at<int>(h, cv::CC_STAT_AREA);
    const bool keep_open = area_px >= min_area_px && cv::mean(g8(box), inside)[0] < 0.5 * level_dn;
    if (!keep_open) mask(box).setTo(255, inside);
  }
}

double cross(const cv::Point2d& o, const cv::Point2d& a, const cv::Point2d& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Feret diameters of a convex polygon (metric): max by all vertex pairs, min by rotating calipers
// (the smallest over edges of the farthest vertex from the edge's line; Toussaint 1983).
void feret(const std::vector<cv::Point2d>& hull, double& fmax, double& fmin, double& angle_deg) {
  fmax = 0.0;
  fmin = hull.size() < 3 ? 0.0 : 1e300;
  angle_deg = 0.0;
  for (size_t i = 0; i < hull.size(); ++i)
    for (size_t j = i + 1; j < hull.size(); ++j) {
      const double d = cv::norm(hull[i] - hull[j]);
      if (d > fmax) {
        fmax = d;
        angle_deg = std::atan2(-(hull[j].y - hull[i].y), hull[j].x - hull[i].x) * 180.0 / std::numbers::pi;
      }
    }
  for (size_t i = 0; i < hull.size() && hull.size() >= 3; ++i) {
    const cv::Point2d& a = hull[i];
    const cv::Point2d& b = hull[(i + 1) % hull.size()];
    const double len = cv::norm(b - a);
    if (len <= 0.0) continue;
    double far = 0.0;
    for (const auto& p : hull) far = std::max(far, std::abs(cross(a, b, p)) / len);
    fmin = std::min(fmin, far);
  }
  if (angle_deg < 0.0) angle_deg += 180.0;
}

}  // namespace

SizingParams load_sizing_params(const std::filesystem::path& file) {
  using core::StorageKind;
  cv::FileStorage fs = open_file_storage(file, "sizing file",
                                         {{"threshold", StorageKind::Text}, {"fixed_threshold", StorageKind::Number},
                                          {"adaptive_block_px", StorageKind::Integer}, {"adaptive_offset", StorageKind::Number},
                                          {"polarity", StorageKind::Text}, {"dark_objects", StorageKind::Flag},
                                          {"split_touching", StorageKind::Flag}, {"fill_holes", StorageKind::Text},
                                          {"seam_radius_px", StorageKind::IntegerOrAuto}, {"seam_depth_dn", StorageKind::NumberOrAuto},
                                          {"open_radius_px", StorageKind::Integer}, {"close_radius_px", StorageKind::Integer},
                                          {"background_radius_px", StorageKind::Integer}, {"min_area_px", StorageKind::Integer},
                                          {"speck_area_rel", StorageKind::Number},
                                          {"split_method", StorageKind::Text}, {"split_level", StorageKind::Number},
                                          {"split_dynamic_px", StorageKind::Number}, {"split_merge_ratio", StorageKind::Number},
                                          {"split_edge_ratio", StorageKind::Number},
                                          {"thickness_ratio", StorageKind::Number}, {"density_kg_m3", StorageKind::Number},
                                          {"sieve_mm", StorageKind::Numbers}});
  SizingParams p;
  auto get = [&](const char* key, auto& v) {
    if (!fs[key].empty()) fs[key] >> v;
  };
  const core::StorageTexts texts = core::storage_texts(file);  // the words FileStorage does not read
  p.threshold = texts.get("threshold", p.threshold);
  get("fixed_threshold", p.fixed_threshold);
  get("adaptive_block_px", p.adaptive_block_px);
  get("adaptive_offset", p.adaptive_offset);
  int dark = -1, split = p.split_touching ? 1 : 0;
  p.polarity = texts.get("polarity", p.polarity);
  get("dark_objects", dark);  // the older spelling: 1 = dark, 0 = bright objects
  get("split_touching", split);
  if (dark >= 0 && !fs["polarity"].empty())
    throw InputError(file.string(), core::line_of_key(file, "dark_objects"), "dark_objects", "expected polarity or dark_objects (its older spelling), not both");
  if (dark >= 0) p.polarity = dark ? "dark" : "bright";
  if (p.polarity != "auto" && p.polarity != "bright" && p.polarity != "dark")
    throw InputError(file.string(), core::line_of_key(file, "polarity"), "polarity", "expected auto, bright or dark, got '" + p.polarity + "'");
  p.split_touching = split != 0;
  get("open_radius_px", p.open_radius_px);
  get("close_radius_px", p.close_radius_px);
  get("background_radius_px", p.background_radius_px);
  get("min_area_px", p.min_area_px);
  const bool radius_auto = texts.get("seam_radius_px", "auto") == "auto";
  const bool depth_auto = texts.get("seam_depth_dn", "auto") == "auto";
  if (!radius_auto) get("seam_radius_px", p.seam_radius_px);
  get("speck_area_rel", p.speck_area_rel);
  if (!depth_auto) get("seam_depth_dn", p.seam_depth_dn);
  get("split_level", p.split_level);
  get("split_dynamic_px", p.split_dynamic_px);
  get("split_merge_ratio", p.split_merge_ratio);
  get("split_edge_ratio", p.split_edge_ratio);
  p.split_method = texts.get("split_method", p.split_method);
  p.fill_holes = texts.get("fill_holes", p.fill_holes);
  get("thickness_ratio", p.thickness_ratio);
  get("density_kg_m3", p.density_kg_m3);
  get("sieve_mm", p.sieve_mm);
  if (p.threshold != "otsu" && p.threshold != "adaptive" && p.threshold != "fixed")
    throw InputError(file.string(), core::line_of_key(file, "threshold"), "threshold", "expected otsu, adaptive or fixed");
  if (p.adaptive_block_px < 3 || p.adaptive_block_px % 2 == 0) throw InputError(file.string(), core::line_of_key(file, "adaptive_block_px"), "adaptive_block_px", "expected an odd number >= 3");
  const auto line = [&](const char* key) { return core::line_of_key(file, key); };
  if (p.adaptive_block_px > 4001) throw InputError(file.string(), line("adaptive_block_px"), "adaptive_block_px", "expected an odd number in [3, 4001]");
  for (const auto& [key, v] : {std::pair<const char*, int>{"background_radius_px", p.background_radius_px}, {"open_radius_px", p.open_radius_px},
                               {"close_radius_px", p.close_radius_px}, {"seam_radius_px", radius_auto ? 0 : p.seam_radius_px}})
    if (v < 0 || v > 1000) throw InputError(file.string(), line(key), key, std::string("expected a radius in [0, 1000] (px)") + (key == std::string("seam_radius_px") ? " or auto" : ""));
  if (!depth_auto && !(p.seam_depth_dn > 0.0 && p.seam_depth_dn <= 255.0))
    throw InputError(file.string(), line("seam_depth_dn"), "seam_depth_dn", "expected a depth in (0, 255] (DN, 8-bit) or auto");
  if (p.min_area_px < 1 || p.min_area_px > 100000000) throw InputError(file.string(), line("min_area_px"), "min_area_px", "expected an area in [1, 1e8] (px)");
  if (!(p.speck_area_rel >= 0.0 && p.speck_area_rel < 1.0)) throw InputError(file.string(), line("speck_area_rel"), "speck_area_rel", "expected a share in [0, 1) of the median blob's area (0 = off)");
  if (!(p.fixed_threshold >= 0.0 && p.fixed_threshold <= 255.0)) throw InputError(file.string(), line("fixed_threshold"), "fixed_threshold", "expected a level in [0, 255] (DN, 8-bit)");
  for (size_t k = 0; k < p.sieve_mm.size(); ++k)
    if (!(p.sieve_mm[k] > 0.0) || (k > 0 && !(p.sieve_mm[k] < p.sieve_mm[k - 1])))
      throw InputError(file.string(), line("sieve_mm"), "sieve_mm", "expected apertures > 0 (mm), largest first, each once");
  if (p.split_method != "merge" && p.split_method != "dynamic" && p.split_method != "level")
    throw InputError(file.string(), line("split_method"), "split_method", "expected merge, dynamic or level, got '" + p.split_method + "'");
  if (p.fill_holes != "auto" && p.fill_holes != "all" && p.fill_holes != "none")
    throw InputError(file.string(), line("fill_holes"), "fill_holes", "expected auto, all or none, got '" + p.fill_holes + "'");
  if (!(p.split_dynamic_px > 0.0 && p.split_dynamic_px <= 1000.0)) throw InputError(file.string(), line("split_dynamic_px"), "split_dynamic_px", "expected a number in (0, 1000] (px)");
  if (!(p.split_merge_ratio > 0.0 && p.split_merge_ratio <= 1.0)) throw InputError(file.string(), line("split_merge_ratio"), "split_merge_ratio", "expected a number in (0, 1]");
  if (!(p.split_edge_ratio >= 0.0 && p.split_edge_ratio <= 1000.0)) throw InputError(file.string(), line("split_edge_ratio"), "split_edge_ratio", "expected a number in [0, 1000] (0 = off)");
  if (!(p.split_level > 0.0 && p.split_level < 1.0)) throw InputError(file.string(), core::line_of_key(file, "split_level"), "split_level", "expected a number in (0, 1)");
  if (!(p.thickness_ratio > 0.0 && p.thickness_ratio <= 1.0)) throw InputError(file.string(), core::line_of_key(file, "thickness_ratio"), "thickness_ratio", "expected a number in (0, 1]");
  if (!(p.density_kg_m3 > 0.0)) throw InputError(file.string(), 0, "density_kg_m3", "expected a density > 0");
  return p;
}

namespace {

// Why the (object-bright) difference image holds no object, or empty: uniform (a range of at most
// 1 DN), or — for Otsu — two classes closer than 3.5 pooled standard deviations with no pixel
// 6 standard deviations above the median and classes closer than 3.5 sigma of the pixel noise seen
// between neighbours, which is what Gaussian noise alone gives (a split at the mean puts the halves
// 2.65 pooled sigma, 1.6 sigma apart) and no image with an object does.
// The uniform case names the input's own grey levels (g8 is inverted for dark objects, or a
// difference to the background).
std::string no_contrast(const cv::Mat& g8, const cv::Mat& image, bool with_background, const SizingParams& p, double otsu_dn) {
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(g8, &lo, &hi);
  if (hi - lo <= 1.0) {
    if (with_background) return fmt::format("the image differs from the background frame by {:g} to {:g} grey levels everywhere", lo, hi);
    cv::Mat grey = image;
    if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    if (image.channels() == 4) cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
    double in_lo = 0.0, in_hi = 0.0;
    cv::minMaxLoc(grey, &in_lo, &in_hi);
    return in_lo == in_hi ? fmt::format("the image is uniform (grey level {:g} everywhere)", in_lo)
                          : fmt::format("the image is uniform (grey levels {:g} to {:g})", in_lo, in_hi);
  }
  if (p.threshold != "otsu") return "";
  std::array<double, 256> h{};
  for (int y = 0; y < g8.rows; ++y)
    for (const uchar* r = g8.ptr<uchar>(y); r < g8.ptr<uchar>(y) + g8.cols; ++r) h[*r] += 1.0;
  double n[2] = {}, m[2] = {}, v[2] = {}, all = 0.0, median = -1.0;
  for (int k = 0; k < 256; ++k) {
    const int c = k > otsu_dn ? 1 : 0;
    n[c] += h[k];
    m[c] += h[k] * k;
  }
  for (int c = 0; c < 2; ++c) m[c] /= std::max(n[c], 1.0);
  for (int k = 0; k < 256; ++k) v[k > otsu_dn ? 1 : 0] += h[k] * (k - m[k > otsu_dn ? 1 : 0]) * (k - m[k > otsu_dn ? 1 : 0]);
  const double total = n[0] + n[1], mean = (n[0] * m[0] + n[1] * m[1]) / total;
  double var = 0.0;
  for (int k = 0; k < 256; ++k) {
    var += h[k] * (k - mean) * (k - mean);
    all += h[k];
    if (median < 0.0 && all >= 0.5 * total) median = k;
  }
  const double pooled = std::sqrt((v[0] + v[1]) / total), sigma = std::sqrt(var / total);
  if (!(m[1] - m[0] < 3.5 * pooled && hi - median < 6.0 * sigma)) return "";  // contrast by the histogram alone
  // The pixel noise from neighbours' differences (a full-frame pass, so only where the histogram says
  // noise): for white noise E|g(x+1) - g(x)| = 2 sigma / sqrt(pi), while a photo of objects with a broad,
  // one-humped histogram (touching gravel) is smooth between neighbours and its classes stand many
  // noise sigmas apart.
  long long sum_abs = 0;
  for (int y = 0; y + 1 < g8.rows; ++y) {
    const uchar* row = g8.ptr<uchar>(y);
    const uchar* below = g8.ptr<uchar>(y + 1);
    for (int x = 0; x + 1 < g8.cols; ++x) sum_abs += std::abs(row[x + 1] - row[x]) + std::abs(below[x] - row[x]);
  }
  const double pairs = 2.0 * (g8.rows - 1.0) * (g8.cols - 1.0);
  const double pixel_sigma = pairs > 0.0 ? std::sqrt(std::numbers::pi) / 2.0 * static_cast<double>(sum_abs) / pairs : 0.0;
  if (m[1] - m[0] < 3.5 * pixel_sigma)
    return fmt::format("no contrast above the noise (Otsu's classes {:.2f} DN apart, {:.1f} noise sigma of the histogram, {:.1f} of neighbouring "
                       "pixels; brightest pixel {:.1f} sigma above the median)",
                       m[1] - m[0], (m[1] - m[0]) / std::max(pooled, 1e-12), (m[1] - m[0]) / std::max(pixel_sigma, 1e-12),
                       (hi - median) / std::max(sigma, 1e-12));
  return "";
}

// The seam cut's radius and depth (SizingParams::seam_radius_px): as set, or auto — on in a packed
// scene only, at half the objects' contrast over their gaps. `grey8`: objects bright (after polarity);
// `otsu_dn`: Otsu's level of grey8 where the threshold already found it, else < 0.
struct SeamCut {
  int radius_px = 0;
  double depth_dn = 0.0;
  std::string how;
};

SeamCut seam_cut(const cv::Mat& grey8, const SizingParams& p, double otsu_dn) {
  const bool radius_auto = p.seam_radius_px == SizingParams::kSeamAuto, depth_auto = p.seam_depth_dn == SizingParams::kSeamAuto;
  SeamCut c{radius_auto ? 0 : p.seam_radius_px, depth_auto ? 0.0 : p.seam_depth_dn, ""};
  if (!radius_auto && c.radius_px <= 0) return {};
  cv::Mat objects;
  const double level = otsu_dn >= 0.0 ? otsu_dn : cv::threshold(grey8, objects, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  if (radius_auto) {
    const double share = border_share_above(grey8, level);
    if (share <= 0.5) {
      c.how = fmt::format("none: {:.0f} % of the border band on the objects' side of Otsu's level {:.0f}, so a ground shows between them "
                          "(seam_radius_px auto cuts seams where the objects fill the border)", 100.0 * share, level);
      return c;
    }
    c.radius_px = SizingParams::kPackedSeamRadiusPx;
    c.how = fmt::format("cut: the objects fill the border ({:.0f} % of the border band on their side of Otsu's level {:.0f}: a packed scene, "
                        "seam_radius_px auto), radius {} px, depth ", 100.0 * share, level, c.radius_px);
  } else {
    c.how = fmt::format("cut: radius {} px, depth ", c.radius_px);
  }
  if (!depth_auto) {
    c.how += fmt::format("{:.0f} DN", c.depth_dn);
    return c;
  }
  if (objects.empty()) objects = grey8 > level;
  const double contrast = cv::mean(grey8, objects)[0] - cv::mean(grey8, ~objects)[0];
  c.depth_dn = std::max(1.0, 0.5 * contrast);
  c.how += fmt::format("{:.0f} DN, half the objects' contrast over their gaps ({:.0f} DN; seam_depth_dn auto)", c.depth_dn, contrast);
  return c;
}

// Objects darker than the background? As the parameters say, or (auto) from the border.
bool dark_objects(const cv::Mat& grey8, const SizingParams& p, std::string& how, bool& guessed) {
  if (p.polarity != "auto") {
    how = p.polarity + " objects (set in the sizing file)";
    return p.polarity == "dark";
  }
  return objects_dark(grey8, how, &guessed);
}

}  // namespace

SizingResult size_particles(const cv::Mat& image, const cv::Mat& background, const PlaneScale& scale, const SizingParams& p) {
  if (image.empty()) throw std::invalid_argument("size_particles: empty image");
  if (!background.empty() && background.size() != image.size()) throw std::invalid_argument("size_particles: background and image differ in size");
  cv::Mat g;
  SizingResult res;
  bool polarity_guessed = false;  // auto, and the objects fill the border
  bool dark_used = false;         // without a background frame: the objects taken as dark
  if (image.depth() == CV_8U && (background.empty() || background.depth() == CV_8U)) {  // 8-bit: no float copies
    auto grey8 = [](const cv::Mat& m) {
      cv::Mat out = m;
      if (m.channels() == 3) cv::cvtColor(m, out, cv::COLOR_BGR2GRAY);
      if (m.channels() == 4) cv::cvtColor(m, out, cv::COLOR_BGRA2GRAY);
      return out;
    };
    const cv::Mat gi = grey8(image);  // may share the caller's pixels: never written
    if (!background.empty()) cv::absdiff(gi, grey8(background), g);
    else if ((dark_used = dark_objects(gi, p, res.polarity, polarity_guessed))) g = 255 - gi;
    else g = gi;
  } else {
    g = grey_dn(image);
    if (!background.empty()) {
      cv::absdiff(g, grey_dn(background), g);
    } else {
      cv::Mat g8;
      g.convertTo(g8, CV_8U);
      if ((dark_used = dark_objects(g8, p, res.polarity, polarity_guessed))) g = 255.0 - g;
    }
  }
  if (!background.empty()) res.polarity = "difference to the background frame";
  if (p.background_radius_px > 0) {  // top-hat: what sticks out of the slowly varying background
    cv::Mat opened;
    const int d = 2 * p.background_radius_px + 1;
    cv::morphologyEx(g, opened, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(d, d)));
    cv::Mat top;
    cv::subtract(g, opened, top);  // a new image: g may share the caller's pixels
    g = top;
  }
  cv::Mat g8;
  if (g.depth() == CV_8U) g8 = g;
  else g.convertTo(g8, CV_8U);
  cv::Mat mask;
  if (p.threshold == "otsu") {
    res.threshold_dn = cv::threshold(g8, mask, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  } else if (p.threshold == "adaptive") {
    cv::adaptiveThreshold(g8, mask, 255, cv::ADAPTIVE_THRESH_GAUSSIAN_C, cv::THRESH_BINARY, p.adaptive_block_px, p.adaptive_offset);
    res.threshold_dn = -1.0;
  } else {
    res.threshold_dn = cv::threshold(g8, mask, p.fixed_threshold, 255, cv::THRESH_BINARY);
  }
  res.no_object = no_contrast(g8, image, !background.empty(), p, res.threshold_dn);
  if (!res.no_object.empty()) mask.setTo(0);
  if (p.open_radius_px > 0) {
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * p.open_radius_px + 1, 2 * p.open_radius_px + 1));
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, k);
  }
  if (p.close_radius_px > 0) {
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * p.close_radius_px + 1, 2 * p.close_radius_px + 1));
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, k);
  }
  // The level a hole is compared with: the global threshold, or Otsu's for the local (adaptive) one.
  cv::Mat otsu_mask;
  const double hole_level_dn = res.threshold_dn >= 0.0 ? res.threshold_dn : cv::threshold(g8, otsu_mask, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  fill_holes(mask, g8, p.fill_holes, hole_level_dn, p.min_area_px);
  const SeamCut seams = seam_cut(g8, p, p.threshold == "fixed" ? -1.0 : hole_level_dn);  // hole_level_dn: Otsu's level but for "fixed"
  res.seams = res.no_object.empty() || seams.how.empty() ? seams.how : "none: the image holds no object";
  if (seams.radius_px > 0 && res.no_object.empty()) {  // dark seams between touching objects: the black top-hat's thin valleys
    // (Serra 1982; Soille 2003, ch. 4), cut after the holes are filled: the black top-hat leaves a
    // seam's end pixel on the outline, so a cut seam is often enclosed and would be filled again. The
    // dark specks it cuts inside an object stay open (a few pixels of area; refilling the holes under
    // min_area_px undid short seams too: gravel 889 -> 691 objects).
    cv::Mat valleys;
    const int d = 2 * seams.radius_px + 1;
    cv::morphologyEx(g8, valleys, cv::MORPH_BLACKHAT, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(d, d)));
    mask.setTo(0, valleys > seams.depth_dn);
  }
  cv::Mat labels, stats, centroids;
  int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S) - 1;
  // The warnings name the sizing key and the value that would turn the choice round.
  const std::string other = dark_used ? "polarity: bright" : "polarity: dark";
  res.warning = background_warning(labels, stats, count,
                                   background.empty() ? "set " + other + " in a sizing file given with --sizing, or give a background frame"
                                                      : "check the background frame: it should show the scene without the objects");
  if (polarity_guessed && res.no_object.empty())
    res.warning += std::string(res.warning.empty() ? "" : "; ") +
                   "the objects fill the image border, so polarity auto took them as brighter than their gaps (if they are darker, set "
                   "polarity: dark in a sizing file given with --sizing)";
  if (p.split_touching)
    split_touching(labels, count, stats, {p.split_method, p.split_level, p.split_dynamic_px, p.split_merge_ratio, p.split_edge_ratio, p.min_area_px}, g8);

  // Pixels per label, in one pass.
  std::vector<double> n(count + 1, 0.0), sx(count + 1, 0.0), sy(count + 1, 0.0), sxx(count + 1, 0.0), syy(count + 1, 0.0),
      sxy(count + 1, 0.0);
  std::vector<cv::Rect> box(count + 1);
  std::vector<int> x0(count + 1, labels.cols), y0(count + 1, labels.rows), x1(count + 1, -1), y1(count + 1, -1);
  std::vector<long> first(count + 1, -1);  // raster index of each label's first pixel
  for (int y = 0; y < labels.rows; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) {
      const int l = row[x];
      if (l <= 0) continue;
      if (first[l] < 0) first[l] = static_cast<long>(y) * labels.cols + x;
      n[l] += 1;
      sx[l] += x;
      sy[l] += y;
      sxx[l] += double(x) * x;
      syy[l] += double(y) * y;
      sxy[l] += double(x) * y;
      x0[l] = std::min(x0[l], x);
      y0[l] = std::min(y0[l], y);
      x1[l] = std::max(x1[l], x);
      y1[l] = std::max(y1[l], y);
    }
  }
  const double kappa = p.thickness_ratio;
  res.labels = cv::Mat::zeros(labels.size(), CV_32S);
  // Descriptors per blob in parallel, numbered afterwards in label order (thread-count independent).
  // Numbered as ImageJ's Analyze Particles numbers them: by the first pixel in raster order (OpenCV's
  // block-based labelling numbers by pairs of rows).
  std::vector<int> kept;
  for (int l = 1; l <= count; ++l)
    if (n[l] >= p.min_area_px) kept.push_back(l);
  if (p.speck_area_rel > 0.0 && !kept.empty()) {  // specks (shadows, dust): small beside the typical blob
    std::vector<double> areas;
    for (int l : kept) areas.push_back(n[l]);
    std::nth_element(areas.begin(), areas.begin() + static_cast<long>(areas.size() / 2), areas.end());
    const double least = p.speck_area_rel * areas[areas.size() / 2];
    std::erase_if(kept, [&](int l) { return n[l] < least; });
  }
  std::sort(kept.begin(), kept.end(), [&](int a, int b) { return first[a] < first[b]; });
  std::vector<Particle> out(kept.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(kept.size())), [&](const cv::Range& range) {
  for (int j = range.start; j < range.end; ++j) {
    const int l = kept[j];
    Particle& q = out[j];
    q.area_px = n[l];
    q.centroid_px = {sx[l] / n[l], sy[l] / n[l]};
    q.bbox = cv::Rect(x0[l], y0[l], x1[l] - x0[l] + 1, y1[l] - y0[l] + 1);
    q.touches_edge = x0[l] == 0 || y0[l] == 0 || x1[l] == labels.cols - 1 || y1[l] == labels.rows - 1;
    const cv::Mat roi = labels(q.bbox) == l;
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(roi, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, q.bbox.tl());
    size_t best = 0;
    for (size_t k = 1; k < contours.size(); ++k)
      if (contours[k].size() > contours[best].size()) best = k;
    q.contour = contours.empty() ? std::vector<cv::Point>{} : contours[best];
    // Convex hull of the pixel outline (pixel corners), in metres on the plane.
    std::vector<cv::Point2f> corners, hull_px;
    for (const auto& c : q.contour)
      for (const float dx : {-0.5f, 0.5f})
        for (const float dy : {-0.5f, 0.5f}) corners.emplace_back(static_cast<float>(c.x) + dx, static_cast<float>(c.y) + dy);
    cv::convexHull(corners, hull_px);
    std::vector<cv::Point2d> hull_m;
    for (const auto& h : hull_px) hull_m.push_back(scale.to_plane_m(h) * 1e3);  // mm
    feret(hull_m, q.feret_max_mm, q.feret_min_mm, q.feret_angle_deg);
    const double s = scale.mm_per_px(q.centroid_px);
    q.area_mm2 = q.area_px * s * s;
    const double perimeter_px = traced_perimeter(traced_outline(roi));  // ImageJ's (imagej_outline.hpp)
    q.perimeter_mm = perimeter_px * s;
    q.ecd_mm = 2.0 * std::sqrt(q.area_mm2 / std::numbers::pi);
    // The ellipse as ImageJ fits it (ij/process/EllipseFitter.java): the axes' ratio from the second
    // moments of the pixels (each with its own extent, 1/12 px^2 per axis), scaled so that the ellipse
    // has the particle's area (pi Major Minor / 4 = Area).
    const double cxx = sxx[l] / n[l] - q.centroid_px.x * q.centroid_px.x + 1.0 / 12.0;
    const double cyy = syy[l] / n[l] - q.centroid_px.y * q.centroid_px.y + 1.0 / 12.0;
    const double cxy = sxy[l] / n[l] - q.centroid_px.x * q.centroid_px.y;
    const double tr = 0.5 * (cxx + cyy), det = std::sqrt(std::max(0.0, 0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy));
    const double l1 = tr + det, l2 = std::max(tr - det, 0.0);
    const double equal_area = l2 > 0.0 ? std::sqrt(q.area_px / (std::numbers::pi * 4.0 * std::sqrt(l1 * l2))) : 1.0;
    q.major_mm = 4.0 * std::sqrt(l1) * equal_area * s;
    q.minor_mm = 4.0 * std::sqrt(l2) * equal_area * s;
    q.ellipse_angle_deg = 0.5 * std::atan2(-2.0 * cxy, cxx - cyy) * 180.0 / std::numbers::pi;
    if (q.ellipse_angle_deg < 0.0) q.ellipse_angle_deg += 180.0;
    const double hull_area_px = cv::contourArea(hull_px);
    q.circularity = std::min(1.0, 4.0 * std::numbers::pi * q.area_px / (perimeter_px * perimeter_px));
    q.solidity = hull_area_px > 0.0 ? std::min(1.0, q.area_px / hull_area_px) : 1.0;
    q.roundness = q.major_mm > 0.0 ? 4.0 * q.area_mm2 / (std::numbers::pi * q.major_mm * q.major_mm) : 1.0;
    q.aspect_ratio = q.minor_mm > 0.0 ? q.major_mm / q.minor_mm : 1.0;
    // Shape model: b = Feret min, c = kappa b; sieve size as sim/ defines it; ellipsoid volume.
    const double b = q.feret_min_mm, c = kappa * b;
    q.sieve_mm = std::sqrt(0.5 * (b * b + c * c));
    q.volume_mm3 = 2.0 / 3.0 * q.area_mm2 * c;
    q.mass_kg = p.density_kg_m3 * q.volume_mm3 * 1e-9;
  }
  });
  for (size_t j = 0; j < out.size(); ++j) {
    out[j].id = static_cast<int>(j) + 1;
    res.labels(out[j].bbox).setTo(out[j].id, labels(out[j].bbox) == kept[j]);
  }
  res.particles = std::move(out);
  return res;
}

Psd particle_psd(const std::vector<Particle>& particles, const std::vector<double>& sieve_mm, double feed_mass_kg) {
  Psd psd;
  psd.sieve_mm = sieve_mm.empty() ? core::sieve_series_mm() : sieve_mm;
  psd.sieve_mm.push_back(0.0);  // pan
  const size_t nk = psd.sieve_mm.size();
  psd.retained_kg.assign(nk, 0.0);
  for (const auto& q : particles) {
    size_t k = 0;  // retained on the first (largest) sieve it does not pass, as sim/ sieves
    while (k + 1 < nk && psd.sieve_mm[k] >= q.sieve_mm) ++k;
    psd.retained_kg[k] += q.mass_kg;
    psd.detected_kg += q.mass_kg;
  }
  psd.total_kg = feed_mass_kg > 0.0 ? std::max(feed_mass_kg, psd.detected_kg) : psd.detected_kg;
  psd.undetected_kg = psd.total_kg - psd.detected_kg;
  double passing = 1.0;
  for (size_t k = 0; k < nk; ++k) {
    const double w = psd.total_kg > 0.0 ? psd.retained_kg[k] / psd.total_kg : 0.0;
    psd.retained_fraction.push_back(w);
    passing -= w;
    psd.cumulative_passing.push_back(std::max(passing, 0.0));
  }
  return psd;
}

double psd_agreement(const std::vector<double>& w1, const std::vector<double>& w2) {
  if (w1.size() != w2.size()) throw std::invalid_argument("psd_agreement: different sieve classes");
  double d = 0.0;
  for (size_t k = 0; k < w1.size(); ++k) d += std::abs(w1[k] - w2[k]);
  return 1.0 - 0.5 * d;
}

}  // namespace crushlab::imaging
