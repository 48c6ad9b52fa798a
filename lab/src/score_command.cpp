// crushlab score: reading the truth and the segmentation (COCO files, a label image), the PSD of both
// sets of masks sized alike, and the outputs (score.hpp).
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <opencv2/imgcodecs.hpp>

#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/core/run_dir.hpp"
#include "crushlab/imaging/image_file.hpp"
#include "crushlab/imaging/sizing.hpp"
#include "crushlab/lab/score.hpp"

namespace crushlab::lab {

namespace {

struct TruthImage {
  int id = 0, width = 0, height = 0;
  std::string file_name;
  std::optional<double> mm_per_px;
};

struct Truth {
  std::map<int, TruthImage> images;
  std::vector<int> categories;
  std::vector<CocoInstance> instances;
};

nlohmann::json parse_json(const std::filesystem::path& file, const std::string& what) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), 0, "", "expected a readable " + what);
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) throw InputError(file.string(), 0, "", "expected " + what + ": the file is no valid JSON");
  return j;
}

const nlohmann::json& member(const nlohmann::json& j, const std::string& key, const std::filesystem::path& file, const std::string& where,
                             bool (nlohmann::json::*is)() const noexcept, const char* kind) {
  if (!j.is_object() || !j.contains(key) || !(j[key].*is)()) throw InputError(file.string(), 0, where + key, std::string("expected ") + kind);
  return j[key];
}

int integer(const nlohmann::json& j, const std::string& key, const std::filesystem::path& file, const std::string& where) {
  const nlohmann::json& v = member(j, key, file, where, &nlohmann::json::is_number_integer, "an integer");
  const bool fits = v.is_number_unsigned() ? v.get<unsigned long long>() <= 0x7FFFFFFFULL : (v.get<long long>() >= -0x7FFFFFFFLL && v.get<long long>() <= 0x7FFFFFFFLL);
  if (!fits) throw InputError(file.string(), 0, where + key, "expected an integer of at most 2^31 - 1 in size");
  return static_cast<int>(v.get<long long>());
}

// An RLE segmentation, compressed (counts a string) or not (counts integers), of the image's size.
core::coco::Rle segmentation(const nlohmann::json& a, const TruthImage& im, const std::filesystem::path& file, const std::string& where) {
  if (!a.contains("segmentation") || !a["segmentation"].is_object())
    throw InputError(file.string(), 0, where + "segmentation",
                     "expected an RLE mask {size: [h, w], counts}; polygons are not read (pycocotools' frPyObjects and encode turn them into RLE)");
  const nlohmann::json& s = a["segmentation"];
  const nlohmann::json& size = member(s, "size", file, where + "segmentation.", &nlohmann::json::is_array, "[height, width]");
  if (size.size() != 2 || !size[0].is_number_integer() || !size[1].is_number_integer() || size[0] != im.height || size[1] != im.width)
    throw InputError(file.string(), 0, where + "segmentation.size", fmt::format("expected [{}, {}], the image's height and width", im.height, im.width));
  core::coco::Rle r{im.height, im.width, {}};
  if (!s.contains("counts")) throw InputError(file.string(), 0, where + "segmentation.counts", "expected the run lengths");
  if (s["counts"].is_string()) {
    try {
      r.counts = core::coco::from_string(s["counts"].get<std::string>());
    } catch (const std::invalid_argument& e) {
      throw InputError(file.string(), 0, where + "segmentation.counts", std::string("expected COCO's compressed counts: ") + e.what());
    }
  } else if (s["counts"].is_array()) {
    for (const auto& c : s["counts"]) {
      if (!c.is_number_unsigned() || c.get<unsigned long long>() > 0xFFFFFFFFULL)
        throw InputError(file.string(), 0, where + "segmentation.counts", "expected run lengths in [0, 2^32)");
      r.counts.push_back(c.get<std::uint32_t>());
    }
  } else {
    throw InputError(file.string(), 0, where + "segmentation.counts", "expected a string (compressed) or a list of run lengths");
  }
  if (!core::coco::covers_image(r))
    throw InputError(file.string(), 0, where + "segmentation.counts", fmt::format("expected runs that sum to {} x {} pixels", im.height, im.width));
  return r;
}

Truth read_truth(const std::filesystem::path& file) {
  const nlohmann::json j = parse_json(file, "COCO ground truth (annotations.coco.json)");
  Truth t;
  const nlohmann::json& images = member(j, "images", file, "", &nlohmann::json::is_array, "a list of images");
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string where = fmt::format("images[{}].", i);
    TruthImage im{integer(images[i], "id", file, where), integer(images[i], "width", file, where), integer(images[i], "height", file, where),
                  member(images[i], "file_name", file, where, &nlohmann::json::is_string, "a file name").get<std::string>(), std::nullopt};
    if (im.width <= 0 || im.height <= 0) throw InputError(file.string(), 0, where + "width", "expected a width and height > 0");
    if (static_cast<std::int64_t>(im.width) * im.height > imaging::kMaxImagePixels)
      throw InputError(file.string(), 0, where + "width", fmt::format("expected an image of at most {} pixels", imaging::kMaxImagePixels));
    if (images[i].contains("crushlab_mm_per_px")) {
      im.mm_per_px = member(images[i], "crushlab_mm_per_px", file, where, &nlohmann::json::is_number, "a scale").get<double>();
      if (!(*im.mm_per_px > 0.0 && std::isfinite(*im.mm_per_px))) throw InputError(file.string(), 0, where + "crushlab_mm_per_px", "expected a scale > 0 (mm per pixel)");
    }
    if (!t.images.emplace(im.id, im).second) throw InputError(file.string(), 0, where + "id", "expected each image id once");
  }
  for (const auto& c : member(j, "categories", file, "", &nlohmann::json::is_array, "a list of categories")) t.categories.push_back(integer(c, "id", file, "categories[]."));
  const nlohmann::json& anns = member(j, "annotations", file, "", &nlohmann::json::is_array, "a list of annotations");
  std::set<long> ids;
  for (size_t i = 0; i < anns.size(); ++i) {
    const std::string where = fmt::format("annotations[{}].", i);
    CocoInstance g;
    g.id = integer(anns[i], "id", file, where);
    // COCO's evaluation keys its matches by annotation id, 0 meaning none: an id 0 or one given twice
    // would be scored differently there than here.
    if (g.id <= 0 || !ids.insert(g.id).second) throw InputError(file.string(), 0, where + "id", "expected each annotation's id once, > 0");
    g.image_id = integer(anns[i], "image_id", file, where);
    g.category_id = integer(anns[i], "category_id", file, where);
    if (!t.images.count(g.image_id)) throw InputError(file.string(), 0, where + "image_id", "expected the id of an image in the file");
    if (std::find(t.categories.begin(), t.categories.end(), g.category_id) == t.categories.end())
      throw InputError(file.string(), 0, where + "category_id", "expected the id of a category in the file");
    if (anns[i].contains("iscrowd")) {
      const int c = integer(anns[i], "iscrowd", file, where);
      if (c != 0 && c != 1) throw InputError(file.string(), 0, where + "iscrowd", "expected 0 or 1");
      g.iscrowd = c == 1;
    }
    g.rle = segmentation(anns[i], t.images.at(g.image_id), file, where);
    t.instances.push_back(std::move(g));
  }
  return t;
}

std::vector<CocoInstance> read_results(const std::filesystem::path& file, const Truth& t) {
  const nlohmann::json j = parse_json(file, "COCO results (a list of detections)");
  if (!j.is_array()) throw InputError(file.string(), 0, "", "expected a list of detections [{image_id, category_id, segmentation, score}]");
  std::vector<CocoInstance> out;
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string where = fmt::format("[{}].", i);
    CocoInstance d;
    d.id = static_cast<long>(i) + 1;
    d.image_id = integer(j[i], "image_id", file, where);
    d.category_id = integer(j[i], "category_id", file, where);
    if (!t.images.count(d.image_id)) throw InputError(file.string(), 0, where + "image_id", "expected the id of an image of the ground truth");
    if (std::find(t.categories.begin(), t.categories.end(), d.category_id) == t.categories.end())
      throw InputError(file.string(), 0, where + "category_id", "expected the id of a category of the ground truth");
    d.score = member(j[i], "score", file, where, &nlohmann::json::is_number, "a score").get<double>();
    if (!std::isfinite(d.score)) throw InputError(file.string(), 0, where + "score", "expected a finite score");
    d.rle = segmentation(j[i], t.images.at(d.image_id), file, where);
    out.push_back(std::move(d));
  }
  return out;
}

const TruthImage& chosen_image(const Truth& t, const ScoreOptions& opt) {
  if (opt.image.empty()) {
    if (t.images.size() != 1) throw InputError("--image", 0, "", fmt::format("expected the truth image the label image shows ({} images in {})", t.images.size(), opt.truth.string()));
    return t.images.begin()->second;
  }
  for (const auto& [id, im] : t.images)
    if (im.file_name == opt.image || std::to_string(id) == opt.image) return im;
  throw InputError("--image", 0, "", "expected a file_name or id of an image in " + opt.truth.string());
}

// The user's label image, checked, as detections (label_instances).
std::vector<CocoInstance> read_label_image(const ScoreOptions& opt, const TruthImage& im, int category) {
  const cv::Mat m = imaging::read_image_file(opt.masks, cv::IMREAD_UNCHANGED);
  if (m.channels() != 1 || (m.depth() != CV_8U && m.depth() != CV_16U))
    throw InputError(opt.masks.string(), 0, "", "expected a label image: one channel, 8 or 16 bit, 0 = background, each object its own value");
  if (m.cols != im.width || m.rows != im.height)
    throw InputError(opt.masks.string(), 0, "", fmt::format("expected {} x {} px, the size of {}: got {} x {}", im.width, im.height, im.file_name, m.cols, m.rows));
  cv::Mat l16;
  m.convertTo(l16, CV_16U);
  return label_instances(l16.ptr<std::uint16_t>(), l16.rows, l16.cols, im.id, category);
}

// The instance's pixels in its box, 1 px of background around (so the crop is never uniform).
cv::Mat crop(const core::coco::Rle& r, const std::array<double, 4>& box) {
  const int x0 = static_cast<int>(box[0]), y0 = static_cast<int>(box[1]);
  cv::Mat c(static_cast<int>(box[3]) + 2, static_cast<int>(box[2]) + 2, CV_8UC1, cv::Scalar(0));
  std::uint64_t at = 0;
  for (size_t j = 0; j < r.counts.size(); ++j) {
    for (std::uint64_t i = at; j % 2 == 1 && i < at + r.counts[j]; ++i)
      c.at<unsigned char>(static_cast<int>(i % static_cast<std::uint64_t>(r.height)) - y0 + 1, static_cast<int>(i / static_cast<std::uint64_t>(r.height)) - x0 + 1) = 255;
    at += r.counts[j];
  }
  return c;
}

// Each mask sized as imaging sizes a blob (descriptors, shape model, mass), taken as it is: no
// threshold choice, opening, hole filling or splitting (each connected part one piece).
std::vector<imaging::Particle> sized(const std::vector<CocoInstance>& instances, double mm_per_px) {
  imaging::SizingParams p;
  p.threshold = "fixed", p.fixed_threshold = 127.0, p.polarity = "bright", p.open_radius_px = 0, p.min_area_px = 1, p.fill_holes = "none";
  p.split_touching = false;
  p.seam_radius_px = 0;  // no seam cut: each mask as it is
  std::vector<imaging::Particle> out;
  for (const CocoInstance& g : instances) {
    if (g.iscrowd || core::coco::area(g.rle) == 0) continue;
    const imaging::SizingResult r = imaging::size_particles(crop(g.rle, core::coco::bbox(g.rle)), {}, imaging::PlaneScale::uniform(mm_per_px), p);
    out.insert(out.end(), r.particles.begin(), r.particles.end());
  }
  return out;
}

}  // namespace

nlohmann::json score_command(const ScoreOptions& opt) {
  if (opt.masks.empty() == opt.results.empty()) throw InputError("--masks", 0, "", "expected one of --masks (a label image) or --results (COCO results JSON)");
  const Truth truth = read_truth(opt.truth);
  std::vector<CocoInstance> truth_used = truth.instances, dets;
  std::optional<double> scale = opt.mm_per_px;
  if (!opt.masks.empty()) {
    const TruthImage& im = chosen_image(truth, opt);
    if (truth.categories.size() != 1) throw InputError(opt.truth.string(), 0, "categories", "expected one category with a label image (--masks)");
    dets = read_label_image(opt, im, truth.categories[0]);
    std::erase_if(truth_used, [&](const CocoInstance& g) { return g.image_id != im.id; });
    if (!scale) scale = im.mm_per_px;
  } else {
    dets = read_results(opt.results, truth);
    if (!scale && truth.images.size() == 1) scale = truth.images.begin()->second.mm_per_px;
  }
  core::prepare_out_dir(opt.out_dir, opt.replace_outputs);
  const CocoScore s = coco_evaluate(truth_used, dets);
  nlohmann::json out = {{"schema", 1}, {"truth", opt.truth.string()}, {"detections", !opt.masks.empty() ? opt.masks.string() : opt.results.string()},
                        {"ap", s.ap}, {"ap50", s.ap50}, {"ap75", s.ap75}, {"ar", s.ar}, {"ap_at_iou", s.ap_at}, {"recall_at_iou", s.recall_at},
                        {"iou_thresholds", coco_iou_thresholds()}, {"truth_count", s.truth_count}, {"detection_count", s.detection_count},
                        {"matched_at_iou_50", s.matched_at_50}, {"count_recall", s.count_recall}, {"count_precision", s.count_precision},
                        {"definition", "COCOeval (iouType segm, area all) with every detection of an image counted (maxDets unlimited); count recall/precision: "
                                       "detections matched at IoU 0.5 over the truth (crowd regions excluded) and over the detections not on a crowd region"}};
  if (scale) {
    const std::vector<imaging::Particle> pt = sized(truth_used, *scale), pd = sized(dets, *scale);
    const imaging::Psd a = imaging::particle_psd(pt, {}), b = imaging::particle_psd(pd, {});
    out["psd_agreement"] = imaging::psd_agreement(b.retained_fraction, a.retained_fraction);
    out["psd"] = {{"sieve_mm", a.sieve_mm}, {"truth", a.retained_fraction}, {"detections", b.retained_fraction}, {"mm_per_px", *scale},
                  {"definition", "1 - 1/2 sum |w_det - w_truth| over the sieve classes; both sets of masks sized by imaging's descriptors and shape model "
                                 "(sizing.hpp, default thickness ratio and density), each connected part a piece"}};
  } else {
    out["psd_agreement"] = nullptr;
    out["psd_note"] = "no scale: give --mm-per-px (a truth image's crushlab_mm_per_px is used when there is one)";
  }
  std::string csv = "image_id,detection_id,truth_id,iou\n";
  for (const CocoMatch& m : s.matches) csv += fmt::format("{},{},{},{:.6f}\n", m.image_id, m.detection_id, m.truth_id, m.iou);
  write_file_atomic(opt.out_dir / "matches.csv", csv);
  const auto fmt_or_dash = [](const nlohmann::json& v) { return v.is_number() ? fmt::format("{:.4f}", v.get<double>()) : std::string("-"); };
  write_file_atomic(opt.out_dir / "score.md",
                    fmt::format("# Segmentation score\n\n{} against {}\n\n| measure | value |\n|---|---|\n| AP@[.5:.95] | {:.4f} |\n| AP50 | {:.4f} |\n"
                                "| AP75 | {:.4f} |\n| AR | {:.4f} |\n| truth pieces | {} |\n| detections | {} |\n| matched at IoU 0.5 | {} |\n"
                                "| count recall | {:.4f} |\n| count precision | {:.4f} |\n| PSD agreement | {} |\n",
                                out["detections"].get<std::string>(), opt.truth.string(), s.ap, s.ap50, s.ap75, s.ar, s.truth_count, s.detection_count,
                                s.matched_at_50, s.count_recall, s.count_precision, fmt_or_dash(out["psd_agreement"])));
  write_json_atomic(opt.out_dir / "score.json", out);
  return out;
}

}  // namespace crushlab::lab
