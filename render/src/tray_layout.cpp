// The tray's layouts: rows of rest poses (apart or touching), or a pour settled as a pile.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "crushlab/render/pile_settle.hpp"
#include "run_parts.hpp"

namespace crushlab::render::run_parts {

namespace {

// Footprint of points on the tray (top view), as a convex polygon in mm.
std::vector<cv::Point2f> footprint(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector2d& shift) {
  std::vector<cv::Point2f> p, hull;
  for (const auto& q : pts) p.emplace_back(static_cast<float>(1e3 * (q.x() + shift.x())), static_cast<float>(1e3 * (q.y() + shift.y())));
  cv::convexHull(p, hull);
  return hull;
}

bool overlaps(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  std::vector<cv::Point2f> inter;
  return cv::intersectConvexConvex(a, b, inter, true) > 0.0f;
}

cv::Rect2d box_of(const std::vector<Eigen::Vector3d>& pts) { return layout_extent({TrayPlacement{.outline = pts}}); }

}  // namespace

cv::Rect2d layout_extent(const std::vector<TrayPlacement>& placed) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& pl : placed)
    for (const auto& p : pl.outline) {
      x0 = std::min(x0, p.x());
      y0 = std::min(y0, p.y());
      x1 = std::max(x1, p.x());
      y1 = std::max(y1, p.y());
    }
  return {x0, y0, x1 - x0, y1 - y0};
}

TrayPlacement placed_at(const Eigen::Quaterniond& orientation, const Eigen::Vector3d& com_world, const Eigen::Vector3d& com_body,
                        const Eigen::Matrix3d& turn, const std::vector<Eigen::Vector3d>& outline) {
  TrayPlacement t;
  const Eigen::Matrix3d q = orientation.toRotationMatrix();
  t.rot = q * turn;
  t.shift = com_world - q * com_body;
  for (const auto& p : outline) t.outline.push_back(t.rot * p + t.shift);
  return t;
}

void layout_rows(std::vector<TrayPlacement>& placed, double gap, bool touching) {
  std::vector<cv::Rect2d> box(placed.size());
  double area = 0.0;
  for (size_t j = 0; j < placed.size(); ++j) {
    box[j] = box_of(placed[j].outline);
    area += (box[j].width + gap) * (box[j].height + gap);
  }
  const double row_width = (touching ? 0.85 : 1.15) * std::sqrt(area);  // about square (sliding shortens touching rows)
  std::vector<size_t> order(placed.size());
  for (size_t j = 0; j < order.size(); ++j) order[j] = j;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return box[a].height > box[b].height; });
  double x = 0.0, y = 0.0, row_h = 0.0;
  std::vector<cv::Point2f> prev_hull;
  for (size_t j : order) {
    if (x > 0.0 && x + box[j].width > row_width) {
      y += row_h + gap;
      x = row_h = 0.0;
      prev_hull.clear();
    }
    Eigen::Vector2d move(x - box[j].x, -y - (box[j].y + box[j].height));  // rows downwards from the top of the image
    if (touching && !prev_hull.empty()) {  // slide left until the convex footprints touch
      double lo = 0.0, hi = box[j].width;
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (overlaps(prev_hull, footprint(placed[j].outline, move - Eigen::Vector2d(mid, 0.0))) ? hi : lo) = mid;
      }
      move.x() -= lo;
    }
    placed[j].shift.head<2>() += move;
    for (auto& p : placed[j].outline) p.head<2>() += move;
    prev_hull = footprint(placed[j].outline, Eigen::Vector2d::Zero());
    x = move.x() + box[j].x + box[j].width + gap;  // right edge of the bounding box, then the gap
    row_h = std::max(row_h, box[j].height);
  }
}

nlohmann::json layout_scattered(std::vector<TrayPlacement>& placed, const std::vector<PileBody>& bodies,
                                const std::vector<Eigen::Quaterniond>& rest, const std::vector<Eigen::Matrix3d>& turn,
                                const std::vector<std::vector<Eigen::Vector3d>>& outline, const SettleParams& sp,
                                double friction_between, double coverage, std::uint64_t seed) {
  std::vector<double> area(placed.size());
  for (size_t j = 0; j < placed.size(); ++j) {  // the rest pose's footprint: its convex hull, mm^2 -> m^2
    const std::vector<cv::Point2f> hull = footprint(placed[j].outline, Eigen::Vector2d::Zero());
    area[j] = 1e-6 * cv::contourArea(hull);
  }
  const PileResult pile = pour_pile(bodies, rest, area, coverage, seed, sp, friction_between);
  for (size_t j = 0; j < placed.size(); ++j) {
    placed[j] = placed_at(pile.bodies[j].orientation, pile.bodies[j].centre_of_mass_m, bodies[j].body.centre_of_mass_m, turn[j], outline[j]);
    placed[j].contacts = pile.bodies[j].contacts;
    placed[j].settled = pile.bodies[j].settled;
    placed[j].settle_s = pile.bodies[j].time_s;
    placed[j].settle_steps = pile.bodies[j].steps;
    placed[j].bodies_touching = pile.bodies_touching[j];
  }
  int settled = 0;
  for (const auto& b : pile.bodies) settled += b.settled ? 1 : 0;
  return {{"settled", pile.settled}, {"bodies_settled", settled}, {"time_s", pile.time_s}, {"steps", pile.steps}, {"coverage", coverage}, {"seed", seed}};
}

}  // namespace crushlab::render::run_parts
