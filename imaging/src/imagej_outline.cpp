#include "imagej_outline.hpp"

#include <cmath>
#include <algorithm>
#include <cstdlib>

namespace crushlab::imaging {

std::vector<cv::Point> traced_outline(const cv::Mat& mask, cv::Point offset) {
  CV_Assert(mask.type() == CV_8U);
  const auto inside = [&](int x, int y) { return x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<uchar>(y, x) != 0; };
  int sx = -1, sy = -1;
  for (int y = 0; y < mask.rows && sx < 0; ++y)
    for (int x = 0; x < mask.cols; ++x)
      if (mask.at<uchar>(y, x) != 0) {
        sx = x;
        sy = y;
        break;
      }
  if (sx < 0) return {};
  // Directions E, S, W, N (image y down); the region is on the right of the direction of travel.
  constexpr int dx[4] = {1, 0, -1, 0}, dy[4] = {0, 1, 0, -1};  // NOLINT
  // The pixels ahead of corner (x, y) on the right and on the left, per direction.
  const auto right_ahead = [&](int d, int x, int y) {
    switch (d) {
      case 0: return inside(x, y);
      case 1: return inside(x - 1, y);
      case 2: return inside(x - 1, y - 1);
      default: return inside(x, y - 1);
    }
  };
  const auto left_ahead = [&](int d, int x, int y) {
    switch (d) {
      case 0: return inside(x, y - 1);
      case 1: return inside(x, y);
      case 2: return inside(x - 1, y);
      default: return inside(x - 1, y - 1);
    }
  };
  // Start at the first pixel's top-left corner going east (the pixel above it is outside).
  // The start corner touches no other pixel of the region, so the walk passes it once: it ends there.
  std::vector<cv::Point> poly{{sx + offset.x, sy + offset.y}};
  int x = sx + 1, y = sy, d = 0;
  while (true) {
    const bool r = right_ahead(d, x, y), l = left_ahead(d, x, y);
    int nd = d;
    if (l) nd = (d + 3) % 4;        // the region goes on to the left (8-connected across a corner too)
    else if (!r) nd = (d + 1) % 4;  // nothing ahead: turn right around the pixel
    if (x == sx && y == sy) break;  // back at the start (arriving northwards, leaving east)
    if (nd != d) poly.emplace_back(x + offset.x, y + offset.y);
    d = nd;
    x += dx[d];
    y += dy[d];
  }
  // ImageJ's polygon starts elsewhere (ij/gui/Wand.java, 2009 version, autoOutline + traceEdge): from
  // the first pixel it moves right to the end of that run and walks down its right edge, recording
  // the first turn from the run's bottom-right corner on. This walk reaches that corner right after
  // poly[1] (the run's top-right corner), so ImageJ's polygon is this one begun at poly[2] — the same
  // cycle, but getTracedPerimeter's corner count depends on where it begins.
  if (poly.size() > 2) std::rotate(poly.begin(), poly.begin() + 2, poly.end());
  return poly;
}

double traced_perimeter(const std::vector<cv::Point>& p) {
  // ImageJ 1.53 PolygonRoi.getTracedPerimeter, for a polygon whose vertices are its turns.
  const int n = static_cast<int>(p.size());
  if (n < 2) return 0.0;
  double sumdx = 0.0, sumdy = 0.0;
  int corners = 0;
  int dx1 = p[0].x - p[n - 1].x, dy1 = p[0].y - p[n - 1].y;
  int side1 = std::abs(dx1) + std::abs(dy1);
  bool corner = false;
  for (int i = 0; i < n; ++i) {
    const int next = i + 1 == n ? 0 : i + 1;
    const int dx2 = p[next].x - p[i].x, dy2 = p[next].y - p[i].y;
    sumdx += std::abs(dx1);
    sumdy += std::abs(dy1);
    const int side2 = std::abs(dx2) + std::abs(dy2);
    if (side1 > 1 || !corner) {
      corner = true;
      ++corners;
    } else {
      corner = false;
    }
    dx1 = dx2;
    dy1 = dy2;
    side1 = side2;
  }
  return sumdx + sumdy - corners * (2.0 - std::sqrt(2.0));
}

}  // namespace crushlab::imaging
