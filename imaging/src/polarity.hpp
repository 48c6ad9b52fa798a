#pragma once
// Which way round the objects are, when there is no background frame to subtract (sizing.hpp,
// polarity: auto): the background is what the image's border shows. Otsu's level splits the grey
// levels in two; when more than three quarters of a band along the border (1 % of the short side, at
// least 2 px) lie above it the background is bright and the objects are dark, else the objects are
// bright. Between a half and three quarters the objects fill the border (a pile of touching stones):
// lit from above, they are brighter than the shadowed gaps between them — a guess, which `how` and the
// result's warning say; a pile on a light table (dark stones, bright gaps) needs polarity set by hand.
// And the warning a demanding user wants when the background itself was taken for an object: the
// largest blob of the threshold (before touching objects are split) touches the border and its convex
// hull spans most (> 50 %) of the image.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "crushlab/imaging/sizing.hpp"

namespace crushlab::imaging {

// The band along the border the rules read: 1 % of the short side, at least 2 px.
int border_band_px(const cv::Mat& image);

// The share of that band above `level` (8-bit grey).
double border_share_above(const cv::Mat& grey8, double level);

// true: objects darker than the background; `how` says why, for size.json. `border_filled` (if
// given) is set when the objects fill the border and the answer is the lit-pile rule's guess.
bool objects_dark(const cv::Mat& grey8, std::string& how, bool* border_filled = nullptr);

// Empty, or the warning that the largest blob looks like the background: `blobs` the connected
// components of the threshold (CV_32S, 1..count) and `stats` theirs (cv::connectedComponentsWithStats);
// `remedy` what to do, in the warning's parentheses (the sizing key and value to set).
std::string background_warning(const cv::Mat& blobs, const cv::Mat& stats, int count, const std::string& remedy);

}  // namespace crushlab::imaging
