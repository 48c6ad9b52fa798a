#pragma once
// `crushlab score`: someone else's instance segmentation scored against crushlab's truth
// (annotations.coco.json, render/src/coco_annotations.hpp) as the vision world scores one: COCO's
// mask AP (Lin et al. 2014, "Microsoft COCO", sec. 5; the COCO API's cocoeval.py, iouType "segm",
// area range "all"), with the image-sizing numbers beside it: count recall and precision at IoU 0.5
// and the PSD agreement of the two sets of masks sized alike.
//
// The evaluation is COCOeval's, step for step: per image and category, detections by descending
// score (ties in input order) matched greedily to the unmatched ground truth of highest IoU >= t,
// crowd regions (iscrowd 1: IoU = intersection / detection area) matched many times and their
// detections ignored; per t in 0.50:0.05:0.95 the precision made monotone and read at the 101 recall
// points 0:0.01:1; AP the mean over them, AR the final recall. One change, stated: every detection of
// an image counts (COCO's maxDets 100 would drop pieces from a tray of hundreds); pycocotools with
// params.maxDets = [N] for N at least the largest detection count per image gives the same numbers.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "crushlab/core/coco_rle.hpp"

namespace crushlab::lab {

struct CocoInstance {
  int image_id = 0, category_id = 1;
  core::coco::Rle rle;
  double score = 1.0;   // detections only
  bool iscrowd = false;  // ground truth only
  long id = 0;          // the annotation's id (truth) or 1.. in input order (detections)
};

struct CocoMatch {  // at IoU 0.5: a detection and the truth it matched (truth_id 0: none)
  int image_id = 0;
  long detection_id = 0, truth_id = 0;
  double iou = 0.0;
};

struct CocoScore {
  std::array<double, 10> ap_at{}, recall_at{};  // per IoU threshold 0.50, 0.55, ..., 0.95
  double ap = 0.0, ap50 = 0.0, ap75 = 0.0, ar = 0.0;  // -1 where no ground truth (as COCOeval)
  long truth_count = 0, detection_count = 0, matched_at_50 = 0;  // truth: not crowd; detections: not ignored
  double count_recall = 0.0, count_precision = 0.0;              // at IoU 0.5
  std::vector<CocoMatch> matches;                                 // every scored detection, at IoU 0.5
};

// Every label of a row-major label image (0 = background) as a detection: score 1 (ties: label order),
// id the label's value.
std::vector<CocoInstance> label_instances(const std::uint16_t* labels, int height, int width, int image_id, int category_id);

// The thresholds as COCOeval builds them (np.linspace(.5, .95, 10)).
std::array<double, 10> coco_iou_thresholds();

CocoScore coco_evaluate(const std::vector<CocoInstance>& truth, const std::vector<CocoInstance>& detections);

struct ScoreOptions {
  std::filesystem::path truth;       // annotations.coco.json (or any COCO ground-truth file with RLE masks)
  std::filesystem::path masks;       // a label image (8- or 16-bit, one channel; 0 = background), or
  std::filesystem::path results;     // COCO results JSON: [{image_id, category_id, segmentation (RLE), score}]
  std::string image;                 // with masks: the truth image's file_name or id (empty: the only image)
  std::optional<double> mm_per_px;   // scale for the PSD; default the truth image's crushlab_mm_per_px
  std::filesystem::path out_dir;
  bool replace_outputs = false;
};

// Writes score.json, score.md and matches.csv (every detection and its truth at IoU 0.5) into out_dir.
nlohmann::json score_command(const ScoreOptions& opt);

}  // namespace crushlab::lab
