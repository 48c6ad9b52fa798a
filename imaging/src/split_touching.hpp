#pragma once
// Splitting of touching objects in a binary mask (internal to imaging/).
//
// Three marker rules on the Euclidean distance map d of each connected blob, then a priority-flood
// watershed of -d from the markers (Meyer 1991; Beucher & Meyer 1993):
//   level   markers where d exceeds `level` of the blob's peak (one threshold for the whole blob: a small
//           piece touching a large one gets no marker of its own);
//   dynamic markers are the h-maxima of d (Soille 2003, sec. 6.3.4): domes rising `dynamic_px` above
//           the saddle to any higher dome (an absolute height: lobes of one large piece become pieces);
//   merge   (default) the h-maxima of a small dynamic over-split the blob, then adjacent regions are
//           merged while the pass between them is wide against the narrower one: the saddle s_ij
//           (the highest d on their shared boundary) against the lower of the two peaks,
//           s_ij / min(p_i, p_j) > merge_ratio, most open pass first. A neck of two touching convex
//           pieces is narrow against each piece's inscribed radius; the waist of one lobed piece is not.
//           This is the contrast ("dynamics") criterion of hierarchical watersheds (Najman & Schmitt
//           1996) made relative to the region's size, so one setting serves 1-px and 100-px pieces.
//           With edge_ratio > 0 and the grey image given, two regions are not merged where their shared
//           boundary is an edge: its mean gradient magnitude (Sobel, on boundary pixels more than 2 px
//           inside the blob) above edge_ratio x the blob's median gradient — boundary saliency (Najman &
//           Schmitt 1996): two pieces meeting in different shades show a line, a waist inside one piece
//           shows only its texture. When two regions merge, their boundaries with a third are pooled
//           (sums and counts), so the test then weighs the union's whole boundary with it. The
//           distance map's watershed line runs through the waist, so a piece lying on another, whose
//           outline is an arc away from the waist, is seldom seen this way. Nearly convex blobs
//           (solidity >= 0.985) are left whole by `merge` without being flooded (split_touching.cpp).
#include <opencv2/core.hpp>

#include <string>

namespace crushlab::imaging {

struct SplitParams {
  std::string method = "merge";  // level | dynamic | merge
  double level = 0.4;            // level: share of the blob's peak
  double dynamic_px = 1.0;       // dynamic, merge: h of the h-maxima (px)
  double merge_ratio = 0.65;     // merge: saddle / lower peak above which two regions are one object
  double edge_ratio = 1.5;       // merge: > 0: no merge across a boundary whose mean gradient exceeds this x the blob's median
  int min_area_px = 6;           // blobs under 4x this are left whole
};

// Splits the labelled blobs 1..count of `labels` (CV_32S, 0 = background) in place; new pieces get
// the labels count+1.., numbered in blob order (the same for any thread count). `count` is updated.
// `grey`: the image the mask was thresholded from (CV_8U, same size), for edge_ratio; may be empty.
void split_touching(cv::Mat& labels, int& count, const cv::Mat& stats, const SplitParams& p, const cv::Mat& grey = cv::Mat());

}  // namespace crushlab::imaging
