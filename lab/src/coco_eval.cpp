// COCO's mask evaluation (the COCO API's PythonAPI/pycocotools/cocoeval.py: evaluateImg, accumulate,
// summarize), for area range "all" and no limit on detections per image (score.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "crushlab/lab/score.hpp"

namespace crushlab::lab {

namespace {

constexpr int kThresholds = 10, kRecallPoints = 101;
constexpr double kSpacing1 = std::numeric_limits<double>::epsilon();  // np.spacing(1)

// An instance's box and area, found once per image (the IoU of every pair reads them).
struct Extent {
  std::array<double, 4> box;
  double area;
};

std::vector<Extent> extents(const std::vector<const CocoInstance*>& v) {
  std::vector<Extent> out;
  for (const CocoInstance* i : v) out.push_back({core::coco::bbox(i->rle), static_cast<double>(core::coco::area(i->rle))});
  return out;
}

// maskApi.c rleIou: crowd ground truth -> intersection over the detection's area.
double mask_iou(const CocoInstance& d, const Extent& de, const CocoInstance& g, const Extent& ge) {
  const std::array<double, 4>&a = de.box, &b = ge.box;
  const bool apart = a[0] >= b[0] + b[2] || b[0] >= a[0] + a[2] || a[1] >= b[1] + b[3] || b[1] >= a[1] + a[3];
  if (apart) return 0.0;
  const double inter = static_cast<double>(core::coco::intersection(d.rle, g.rle));
  const double u = g.iscrowd ? de.area : de.area + ge.area - inter;
  return u > 0.0 ? inter / u : 0.0;
}

// One image and category: evaluateImg.
struct ImageEval {
  std::vector<double> scores;                 // detections by descending score (stable)
  std::vector<const CocoInstance*> dets;      // in that order
  std::vector<std::array<long, kThresholds>> det_match;  // per detection: 1 + index of its truth, 0 = none
  std::vector<std::array<char, kThresholds>> det_ignored;
  std::vector<double> det_iou50;              // IoU with the truth matched at t = 0.5
  std::vector<char> truth_ignored;            // sorted: not ignored first
  std::vector<const CocoInstance*> truth;
};

ImageEval evaluate_image(std::vector<const CocoInstance*> gt, std::vector<const CocoInstance*> dt, const std::array<double, 10>& thr) {
  ImageEval e;
  std::stable_sort(gt.begin(), gt.end(), [](const CocoInstance* a, const CocoInstance* b) { return !a->iscrowd && b->iscrowd; });
  std::stable_sort(dt.begin(), dt.end(), [](const CocoInstance* a, const CocoInstance* b) { return a->score > b->score; });
  e.truth = gt, e.dets = dt;
  for (const CocoInstance* g : gt) e.truth_ignored.push_back(g->iscrowd ? 1 : 0);
  const std::vector<Extent> de = extents(dt), ge = extents(gt);
  std::vector<std::vector<double>> iou(dt.size(), std::vector<double>(gt.size(), 0.0));
  for (size_t d = 0; d < dt.size(); ++d)
    for (size_t g = 0; g < gt.size(); ++g) iou[d][g] = mask_iou(*dt[d], de[d], *gt[g], ge[g]);
  e.det_match.assign(dt.size(), {});
  e.det_ignored.assign(dt.size(), {});
  e.det_iou50.assign(dt.size(), 0.0);
  for (int t = 0; t < kThresholds; ++t) {
    std::vector<long> truth_match(gt.size(), 0);
    for (size_t d = 0; d < dt.size(); ++d) {
      double best = std::min(thr[t], 1.0 - 1e-10);
      long m = -1;
      for (size_t g = 0; g < gt.size(); ++g) {
        if (truth_match[g] > 0 && !gt[g]->iscrowd) continue;  // taken
        if (m > -1 && !e.truth_ignored[m] && e.truth_ignored[g]) break;  // a real match beats any crowd
        if (iou[d][g] < best) continue;
        best = iou[d][g];
        m = static_cast<long>(g);
      }
      if (m == -1) continue;
      e.det_ignored[d][t] = e.truth_ignored[m];
      e.det_match[d][t] = m + 1;
      truth_match[m] = static_cast<long>(d) + 1;
      if (t == 0) e.det_iou50[d] = iou[d][m];
    }
  }
  for (const CocoInstance* d : dt) e.scores.push_back(d->score);
  return e;
}

// accumulate for one category: precision at the recall points and the final recall, per threshold;
// false where the category has no ground truth that counts.
bool accumulate(const std::vector<ImageEval>& evals, std::array<std::array<double, kRecallPoints>, kThresholds>& precision,
                std::array<double, kThresholds>& recall) {
  std::vector<double> scores;
  std::vector<std::pair<size_t, size_t>> at;  // (image eval, detection)
  long truth_counted = 0;
  for (size_t i = 0; i < evals.size(); ++i) {
    for (size_t d = 0; d < evals[i].dets.size(); ++d) scores.push_back(evals[i].scores[d]), at.emplace_back(i, d);
    for (char ig : evals[i].truth_ignored) truth_counted += ig ? 0 : 1;
  }
  if (truth_counted == 0) return false;
  std::vector<size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] > scores[b]; });
  for (int t = 0; t < kThresholds; ++t) {
    std::vector<double> rc, pr;
    double tp = 0.0, fp = 0.0;
    for (size_t k : order) {
      const ImageEval& e = evals[at[k].first];
      const size_t d = at[k].second;
      const bool ignored = e.det_ignored[d][t] != 0, matched = e.det_match[d][t] != 0;
      tp += matched && !ignored ? 1.0 : 0.0;
      fp += !matched && !ignored ? 1.0 : 0.0;
      rc.push_back(tp / static_cast<double>(truth_counted));
      pr.push_back(tp / (fp + tp + kSpacing1));
    }
    recall[t] = rc.empty() ? 0.0 : rc.back();
    for (size_t i = pr.size(); i-- > 1;)
      if (pr[i] > pr[i - 1]) pr[i - 1] = pr[i];
    precision[t].fill(0.0);
    for (int r = 0; r < kRecallPoints; ++r) {
      const double level = r == kRecallPoints - 1 ? 1.0 : r * (1.0 / (kRecallPoints - 1));  // np.linspace(0, 1, 101)
      const size_t i = static_cast<size_t>(std::lower_bound(rc.begin(), rc.end(), level) - rc.begin());  // searchsorted 'left'
      if (i >= pr.size()) break;  // cocoeval's IndexError: the remaining points stay 0
      precision[t][r] = pr[i];
    }
  }
  return true;
}

}  // namespace

std::vector<CocoInstance> label_instances(const std::uint16_t* labels, int height, int width, int image_id, int category_id) {
  const std::uint16_t top = height > 0 && width > 0
                                ? *std::max_element(labels, labels + static_cast<std::ptrdiff_t>(height) * static_cast<std::ptrdiff_t>(width))
                                : std::uint16_t{0};
  const std::vector<core::coco::Rle> rle = core::coco::encode_labels(labels, height, width, top);
  std::vector<CocoInstance> out;
  for (size_t k = 1; k < rle.size(); ++k)
    if (core::coco::area(rle[k]) > 0) out.push_back({image_id, category_id, rle[k], 1.0, false, static_cast<long>(k)});
  return out;
}

std::array<double, 10> coco_iou_thresholds() {
  std::array<double, 10> t{};
  const double step = (0.95 - 0.5) / 9.0;
  for (int i = 0; i < 10; ++i) t[i] = i * step + 0.5;
  t[9] = 0.95;
  return t;
}

CocoScore coco_evaluate(const std::vector<CocoInstance>& truth, const std::vector<CocoInstance>& detections) {
  const std::array<double, 10> thr = coco_iou_thresholds();
  std::map<int, std::map<int, std::pair<std::vector<const CocoInstance*>, std::vector<const CocoInstance*>>>> by;  // category -> image
  for (const CocoInstance& g : truth) by[g.category_id][g.image_id].first.push_back(&g);
  // Detections of a category the truth holds no piece of are false positives (they count in the
  // detections; that category has no AP, as in cocoeval). The readers refuse categories the truth
  // does not name.
  for (const CocoInstance& d : detections) by[d.category_id][d.image_id].second.push_back(&d);
  CocoScore s;
  double ap_sum = 0.0, ap50_sum = 0.0, ap75_sum = 0.0, ar_sum = 0.0;
  long ap_n = 0, ap50_n = 0, ap75_n = 0, ar_n = 0;
  std::array<double, kThresholds> ap_t{}, rc_t{};
  std::array<long, kThresholds> n_t{};
  for (const auto& [category, images] : by) {
    std::vector<ImageEval> evals;
    for (const auto& [image, pair] : images) {
      evals.push_back(evaluate_image(pair.first, pair.second, thr));
      const ImageEval& e = evals.back();
      for (char ig : e.truth_ignored) s.truth_count += ig ? 0 : 1;
      for (size_t d = 0; d < e.dets.size(); ++d) {
        const long m = e.det_match[d][0];
        if (e.det_ignored[d][0]) continue;
        ++s.detection_count;
        s.matched_at_50 += m != 0 ? 1 : 0;
        s.matches.push_back({image, e.dets[d]->id, m != 0 ? e.truth[m - 1]->id : 0, e.det_iou50[d]});
      }
    }
    std::array<std::array<double, kRecallPoints>, kThresholds> precision{};
    std::array<double, kThresholds> recall{};
    if (!accumulate(evals, precision, recall)) continue;
    for (int t = 0; t < kThresholds; ++t) {
      const double mean_t = std::accumulate(precision[t].begin(), precision[t].end(), 0.0) / kRecallPoints;
      ap_sum += mean_t * kRecallPoints, ap_n += kRecallPoints;
      if (t == 0) ap50_sum += mean_t, ++ap50_n;
      if (t == 5) ap75_sum += mean_t, ++ap75_n;
      ar_sum += recall[t], ++ar_n;
      ap_t[t] += mean_t, rc_t[t] += recall[t], ++n_t[t];
    }
  }
  s.ap = ap_n ? ap_sum / static_cast<double>(ap_n) : -1.0;
  s.ap50 = ap50_n ? ap50_sum / static_cast<double>(ap50_n) : -1.0;
  s.ap75 = ap75_n ? ap75_sum / static_cast<double>(ap75_n) : -1.0;
  s.ar = ar_n ? ar_sum / static_cast<double>(ar_n) : -1.0;
  for (int t = 0; t < kThresholds; ++t) {
    s.ap_at[t] = n_t[t] ? ap_t[t] / static_cast<double>(n_t[t]) : -1.0;
    s.recall_at[t] = n_t[t] ? rc_t[t] / static_cast<double>(n_t[t]) : -1.0;
  }
  s.count_recall = s.truth_count ? static_cast<double>(s.matched_at_50) / static_cast<double>(s.truth_count) : 0.0;
  s.count_precision = s.detection_count ? static_cast<double>(s.matched_at_50) / static_cast<double>(s.detection_count) : 0.0;
  return s;
}

}  // namespace crushlab::lab
