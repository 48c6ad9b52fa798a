#include "split_touching.hpp"
#include "component_box.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <map>
#include <numeric>
#include <queue>
#include <vector>

namespace crushlab::imaging {

namespace {

// One blob's split: its regions (1..n inside the blob, box-local), or n < 2 when it stays whole.
struct Split {
  int n = 0;
  cv::Rect box;
  cv::Mat regions;
};

// The 8-neighbourhood, edge neighbours first: blobs are 8-connected components, so the flood must reach
// a pixel joined to its blob by a corner only.
constexpr int kNeighbours[8][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, -1}, {-1, 1}, {1, -1}, {1, 1}};

// Reconstruction by dilation of `marker` under `mask` (both CV_32F, marker <= mask), in place:
// raster and anti-raster scans over the 8-neighbourhood until nothing changes (Vincent 1993, sec. 4.2)
// — a few scans where repeated 3 x 3 dilations need one per pixel of the blob's radius.
void reconstruct(cv::Mat& rec, const cv::Mat& mask) {
  const int rows = rec.rows, cols = rec.cols;
  for (bool changed = true; changed;) {
    changed = false;
    for (int pass = 0; pass < 2; ++pass) {
      const int y0 = pass == 0 ? 0 : rows - 1, dy = pass == 0 ? 1 : -1;
      const int x0 = pass == 0 ? 0 : cols - 1, dx = pass == 0 ? 1 : -1;
      for (int y = y0; y >= 0 && y < rows; y += dy) {
        float* r = rec.ptr<float>(y);
        const float* prev = y - dy >= 0 && y - dy < rows ? rec.ptr<float>(y - dy) : nullptr;
        const float* top = mask.ptr<float>(y);
        for (int x = x0; x >= 0 && x < cols; x += dx) {
          float v = r[x];
          if (x - dx >= 0 && x - dx < cols) v = std::max(v, r[x - dx]);  // the neighbours already scanned
          if (prev) {
            v = std::max(v, prev[x]);
            if (x - 1 >= 0) v = std::max(v, prev[x - 1]);
            if (x + 1 < cols) v = std::max(v, prev[x + 1]);
          }
          v = std::min(v, top[x]);
          if (v != r[x]) {
            r[x] = v;
            changed = true;
          }
        }
      }
    }
  }
}

// Markers of the h-maxima transform (Soille 2003, sec. 6.3.4): the regional maxima of the
// reconstruction of d - h under d — one per dome rising at least h above its pass to any higher dome
// (two domes of one height joined by a pass less than h below them share one plateau: one marker).
// A regional maximum of rec is where rec stands above the reconstruction of rec - eps under rec.
cv::Mat h_maxima(const cv::Mat& d, const cv::Mat& inside, double h) {
  cv::Mat rec = cv::max(d - h, 0.0);
  reconstruct(rec, d);
  // Smaller than the steps that make a dome (a flat-topped dome's false tops join its true one in the
  // 8-connected labelling of the markers), larger than float rounding of distances up to 1,000 px.
  constexpr float kEps_px = 1e-3F;
  cv::Mat lowered = cv::max(rec - kEps_px, 0.0);
  reconstruct(lowered, rec);
  cv::Mat tops = (rec - lowered > 0.5F * kEps_px) & inside;
  return tops;
}

// Floods the relief -d inside `c` from the labelled markers, highest d first (priority-flood watershed,
// Meyer 1991; Beucher & Meyer 1993). Every pixel of `c` gets the label of its first labelled neighbour in a
// fixed order, so there are no watershed lines. cv::watershed floods by colour differences between
// neighbours, not by a relief: on a distance map it grows markers by plain distance and lets a large
// fragment swallow a small one.
void flood(cv::Mat& markers, const cv::Mat& d, const cv::Mat& c) {
  struct Item {
    float depth;
    long order;
    int y, x;
    bool operator<(const Item& o) const { return depth != o.depth ? depth < o.depth : order > o.order; }  // max-heap on d
  };
  std::priority_queue<Item> queue;
  long order = 0;
  auto inside = [&](int y, int x) { return y >= 0 && x >= 0 && y < c.rows && x < c.cols; };
  auto push_neighbours = [&](int y, int x) {
    for (const auto& step : kNeighbours) {
      const int yy = y + step[0], xx = x + step[1];
      if (!inside(yy, xx) || !c.at<unsigned char>(yy, xx) || markers.at<int>(yy, xx) != 0) continue;
      markers.at<int>(yy, xx) = -1;  // queued
      queue.push({d.at<float>(yy, xx), order++, yy, xx});
    }
  };
  for (int y = 0; y < c.rows; ++y)
    for (int x = 0; x < c.cols; ++x)
      if (markers.at<int>(y, x) > 0) push_neighbours(y, x);
  while (!queue.empty()) {
    const Item it = queue.top();
    queue.pop();
    int label = 0;
    for (const auto& step : kNeighbours) {
      const int yy = it.y + step[0], xx = it.x + step[1];
      if (inside(yy, xx) && markers.at<int>(yy, xx) > 0) {
        label = markers.at<int>(yy, xx);
        break;
      }
    }
    markers.at<int>(it.y, it.x) = label;
    push_neighbours(it.y, it.x);
  }
}

constexpr float kEdgeClear_px = 2.0F;  // boundary pixels nearer the outline than this are not weighed for edges

// Merges adjacent regions 1..n of `regions` while the most open pass between two of them is nearly as
// wide as the narrower one: saddle / min(peak_i, peak_j) > ratio (see split_touching.hpp), unless the
// mean gradient on their shared boundary exceeds edge_limit (with `grad` given and edge_limit > 0).
// Returns the number of regions left, relabelled 1..m in order of their smallest old label.
int merge_regions(cv::Mat& regions, const cv::Mat& d, int n, double ratio, const cv::Mat& grad, double edge_limit) {
  std::vector<float> peak(n + 1, 0.0F);
  std::vector<std::map<int, float>> pass(n + 1);  // pass[i][j]: the saddle between regions i and j
  std::vector<std::map<int, std::array<double, 2>>> edge(n + 1);  // edge[i][j]: sum and count of the gradient on their boundary
  const bool edges = !grad.empty() && edge_limit > 0.0;
  for (int y = 0; y < regions.rows; ++y)
    for (int x = 0; x < regions.cols; ++x) {
      const int a = regions.at<int>(y, x);
      if (a <= 0) continue;
      const float da = d.at<float>(y, x);
      peak[a] = std::max(peak[a], da);
      // Edge neighbours only (right and down: each pair once): a pair across a corner has a pixel on each
      // side of the watershed line near the ridge and overstates the pass (merged gravel: 984 px blobs).
      for (const auto& step : {std::array<int, 2>{0, 1}, {1, 0}}) {
        const int yy = y + step[0], xx = x + step[1];
        if (yy >= regions.rows || xx < 0 || xx >= regions.cols) continue;
        const int b = regions.at<int>(yy, xx);
        if (b <= 0 || b == a) continue;
        const float s = std::min(da, d.at<float>(yy, xx));
        float& ab = pass[a][b];
        ab = std::max(ab, s);
        pass[b][a] = ab;
        if (edges && s > kEdgeClear_px) {  // off the blob's outline, whose own step the Sobel window sees
          auto& e = edge[std::min(a, b)][std::max(a, b)];
          e[0] += 0.5 * (grad.at<float>(y, x) + grad.at<float>(yy, xx));
          e[1] += 1.0;
        }
      }
    }
  std::vector<int> root(n + 1);
  std::iota(root.begin(), root.end(), 0);
  for (;;) {
    int best_a = 0, best_b = 0;
    double best = ratio;
    for (int a = 1; a <= n; ++a) {
      if (root[a] != a) continue;
      for (const auto& [b, s] : pass[a]) {
        if (b < a) continue;  // each pair once, lowest label first: ties go to the first pair in order
        const double r = s / std::min(peak[a], peak[b]);
        if (edges) {  // a line of strong gradient between them: two pieces, one lying against the other
          const auto& e = edge[a][b];
          if (e[1] > 0.0 && e[0] / e[1] > edge_limit) continue;
        }
        if (r > best) {
          best = r;
          best_a = a;
          best_b = b;
        }
      }
    }
    if (best_a == 0) break;
    // Fold best_b into best_a: its passes to others become best_a's (the higher saddle of the two).
    root[best_b] = best_a;
    peak[best_a] = std::max(peak[best_a], peak[best_b]);
    for (const auto& [k, s] : pass[best_b]) {
      pass[k].erase(best_b);
      if (edges && k != best_a) {  // best_b's boundary with k becomes part of best_a's
        const auto& eb = edge[std::min(best_b, k)][std::max(best_b, k)];
        auto& ea = edge[std::min(best_a, k)][std::max(best_a, k)];
        ea[0] += eb[0];
        ea[1] += eb[1];
      }
      if (k == best_a) continue;
      float& ak = pass[best_a][k];
      ak = std::max(ak, s);
      pass[k][best_a] = ak;
    }
    pass[best_b].clear();
    pass[best_a].erase(best_b);
  }
  std::vector<int> final_label(n + 1, 0);
  int m = 0;
  for (int a = 1; a <= n; ++a) {
    int r = a;
    while (root[r] != r) r = root[r];
    if (final_label[r] == 0) final_label[r] = ++m;
    final_label[a] = final_label[r];
  }
  for (int y = 0; y < regions.rows; ++y)
    for (int x = 0; x < regions.cols; ++x) {
      int& v = regions.at<int>(y, x);
      if (v > 0) v = final_label[v];
    }
  return m;
}

// A blob without holes whose outline fills its convex hull to kConvexSolidity is left whole by the merge
// rule without its reconstruction and flood (a flying ball, a single cell): the distance map of a
// convex set is concave (one dome), and a nearly convex blob's domes, if several, are joined by passes
// near their peaks (two discs 0.9 r apart: solidity 0.987, pass 0.89 of the peak), far above
// merge_ratio. What the skip gives up: the edge test could keep such a heavily overlapping pair in two
// shades apart (on the rendered trays no count changed). Small blobs' staircase outlines stay under the
// bar and take the full path; `dynamic` and `level` never skip.
constexpr double kConvexSolidity = 0.985;

bool convex(const cv::Mat& c) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(c.clone(), contours, cv::RETR_CCOMP, cv::CHAIN_APPROX_SIMPLE);
  if (contours.size() != 1) return false;  // a hole
  std::vector<cv::Point> hull;
  cv::convexHull(contours[0], hull);
  const double hull_area = cv::contourArea(hull);
  return hull_area > 0.0 && cv::contourArea(contours[0]) >= kConvexSolidity * hull_area;
}

Split split_one(const cv::Mat& labels, const cv::Mat& grey, const cv::Mat& stats, int id, const SplitParams& p) {
  Split out;
  if (stats.at<int>(id, cv::CC_STAT_AREA) < 4LL * p.min_area_px) return out;
  const cv::Rect box = component_box(stats, id);
  const cv::Mat c = labels(box) == id;
  if (p.method == "merge" && convex(c)) return out;
  cv::Mat d, padded;  // distance to the blob's outside, with a one-pixel frame so the box edge counts as outside
  cv::copyMakeBorder(c, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::distanceTransform(padded, d, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  d = d(cv::Rect(1, 1, c.cols, c.rows));
  double peak_px = 0.0;
  cv::minMaxLoc(d, nullptr, &peak_px, nullptr, nullptr, c);
  if (peak_px < 2.0) return out;
  const cv::Mat seeds = p.method == "level" ? cv::Mat((d > p.level * peak_px) & c) : h_maxima(d, c, p.dynamic_px);
  cv::Mat regions;
  int n = cv::connectedComponents(seeds, regions, 8, CV_32S) - 1;
  if (n < 2) return out;
  flood(regions, d, c);
  if (p.method == "merge") {
    cv::Mat grad;  // gradient magnitude (Sobel) of the grey image over the blob, and its median there
    double limit = 0.0;
    if (p.edge_ratio > 0.0 && !grey.empty()) {
      cv::Mat g, gx, gy;
      grey(box).convertTo(g, CV_32F);
      cv::Sobel(g, gx, CV_32F, 1, 0, 3, 0.125, 0.0, cv::BORDER_REPLICATE);  // 1/8: DN per pixel
      cv::Sobel(g, gy, CV_32F, 0, 1, 3, 0.125, 0.0, cv::BORDER_REPLICATE);
      cv::magnitude(gx, gy, grad);
      std::vector<float> inside;
      for (int y = 0; y < c.rows; ++y)
        for (int x = 0; x < c.cols; ++x)
          if (c.at<std::uint8_t>(y, x)) inside.push_back(grad.at<float>(y, x));
      std::nth_element(inside.begin(), inside.begin() + static_cast<long>(inside.size() / 2), inside.end());
      limit = p.edge_ratio * std::max(inside[inside.size() / 2], 1.0F);  // at least 1 DN/px: a flat blob has no texture to compare with
    }
    n = merge_regions(regions, d, n, p.merge_ratio, grad, limit);
  }
  if (n < 2) return out;
  out.n = n;
  out.box = box;
  out.regions = regions;
  return out;
}

}  // namespace

void split_touching(cv::Mat& labels, int& count, const cv::Mat& stats, const SplitParams& p, const cv::Mat& grey) {
  std::vector<Split> parts(static_cast<size_t>(count) + 1);
  cv::parallel_for_(cv::Range(1, count + 1), [&](const cv::Range& r) {
    for (int id = r.start; id < r.end; ++id) parts[id] = split_one(labels, grey, stats, id, p);
  });
  int next = count + 1;
  for (int id = 1; id <= count; ++id) {
    const Split& sp = parts[id];
    if (sp.n < 2) continue;
    cv::Mat r = labels(sp.box);
    for (int y = 0; y < r.rows; ++y)
      for (int x = 0; x < r.cols; ++x) {
        if (r.at<int>(y, x) != id) continue;
        const int m = sp.regions.at<int>(y, x);
        r.at<int>(y, x) = m >= 1 && m <= sp.n ? (m == 1 ? id : next + m - 2) : 0;
      }
    next += sp.n - 1;
  }
  count = next - 1;
}

}  // namespace crushlab::imaging
