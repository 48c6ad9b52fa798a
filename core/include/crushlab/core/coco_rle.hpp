#pragma once
// core: COCO's run-length encoding of instance masks (the COCO data format, cocodataset.org
// "Data format" sec. 1 and "Results format" sec. 4; the reference code is the COCO API's
// common/maskApi.c by Dollar and Lin). A mask of h x w pixels is read in column-major order (x
// outer, y inner: index x h + y); `counts` alternate runs of 0s and 1s, starting with 0s (a mask
// whose first pixel is set starts with a zero run). The compressed form is the API's
// rleToString: each count (from the third on, less the count two before it) in 5-bit groups, low
// first, 0x20 set on every group but the last, the last group's 0x10 the sign, each group + 48 as
// one character.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace crushlab::core::coco {

struct Rle {
  int height = 0, width = 0;
  std::vector<std::uint32_t> counts;
};

// Every instance of a row-major label image (0 = background) in one column-major pass:
// result[k] is the RLE of label k (1..max_label; an absent label has one zero run of h x w).
std::vector<Rle> encode_labels(const std::uint16_t* labels_row_major, int height, int width, int max_label);

// One binary mask (row-major, nonzero = set).
Rle encode_mask(const std::uint8_t* mask_row_major, int height, int width);

// Row-major 0/1 pixels of an RLE.
std::vector<std::uint8_t> decode(const Rle& rle);

std::string to_string(const std::vector<std::uint32_t>& counts);
// The inverse; throws std::invalid_argument on a character outside '0'..'o' or a count that
// comes out negative or past 2^32 (a damaged string).
std::vector<std::uint32_t> from_string(std::string_view text);

// Set pixels; the bounding box [x, y, width, height] in pixels as the COCO API's rleToBbox
// (all zero for an empty mask); the pixels set in both (COCO API's rleArea of rleMerge(a, b, and)).
std::uint64_t area(const Rle& rle);
std::array<double, 4> bbox(const Rle& rle);
std::uint64_t intersection(const Rle& a, const Rle& b);

// Whether the counts cover exactly height x width pixels.
bool covers_image(const Rle& rle);

}  // namespace crushlab::core::coco
