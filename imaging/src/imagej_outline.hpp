#pragma once
// The particle outline as ImageJ traces it (ij/gui/Wand.java autoOutline, the "traced" polygon of
// Analyze Particles): the outer boundary along pixel edges, vertices at the pixel corners where it
// turns, 8-connected (a diagonal step between pixels that touch at a corner is inside). Its perimeter
// is ImageJ's for traced ROIs (ij/gui/PolygonRoi.java getTracedPerimeter): the sum of the edge lengths
// less (2 - sqrt 2) per corner that it cuts, which makes a digitised disc's perimeter close to 2 pi r.
#include <opencv2/core.hpp>
#include <vector>

namespace crushlab::imaging {

// The outer boundary of the 8-connected region of non-zero pixels that holds the first non-zero pixel
// in raster order of `mask` (CV_8U); corner coordinates (pixel (x, y) spans x..x+1, y..y+1), in the
// mask's frame plus `offset`, in ImageJ's order: clockwise as seen, from the first turn at or after
// the bottom-right corner of the first pixel's run (imagej_outline.cpp). Empty for an empty mask.
std::vector<cv::Point> traced_outline(const cv::Mat& mask, cv::Point offset = {0, 0});

// ImageJ's perimeter of a traced polygon (pixels).
double traced_perimeter(const std::vector<cv::Point>& polygon);

}  // namespace crushlab::imaging
