#include "crushlab/core/coco_rle.hpp"

#include <algorithm>
#include <stdexcept>

namespace crushlab::core::coco {

std::vector<Rle> encode_labels(const std::uint16_t* labels, int height, int width, int max_label) {
  const std::uint64_t n = static_cast<std::uint64_t>(height) * static_cast<std::uint64_t>(width);
  std::vector<Rle> out(static_cast<size_t>(max_label) + 1, Rle{height, width, {}});
  std::vector<std::uint64_t> end(out.size(), 0);  // one past each label's last set pixel, column-major
  for (int x = 0; x < width; ++x)
    for (int y = 0; y < height; ++y) {
      const int k = labels[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)];
      if (k == 0 || k > max_label) continue;
      const std::uint64_t at = static_cast<std::uint64_t>(x) * static_cast<std::uint64_t>(height) + static_cast<std::uint64_t>(y);
      std::vector<std::uint32_t>& c = out[k].counts;
      if (!c.empty() && end[k] == at) {
        ++c.back();
      } else {
        c.push_back(static_cast<std::uint32_t>(at - end[k]));  // zeros before this run (0 at the first pixel)
        c.push_back(1);
      }
      end[k] = at + 1;
    }
  for (size_t k = 1; k < out.size(); ++k)
    if (out[k].counts.empty() || end[k] < n) out[k].counts.push_back(static_cast<std::uint32_t>(n - end[k]));
  return out;
}

Rle encode_mask(const std::uint8_t* mask, int height, int width) {
  std::vector<std::uint16_t> labels(static_cast<size_t>(height) * static_cast<size_t>(width));
  for (size_t i = 0; i < labels.size(); ++i) labels[i] = mask[i] != 0 ? 1 : 0;
  return encode_labels(labels.data(), height, width, 1)[1];
}

std::vector<std::uint8_t> decode(const Rle& rle) {
  if (!covers_image(rle)) throw std::invalid_argument("COCO RLE: the counts do not cover height x width pixels");
  std::vector<std::uint8_t> out(static_cast<size_t>(rle.height) * static_cast<size_t>(rle.width), 0);
  std::uint64_t at = 0;
  for (size_t j = 0; j < rle.counts.size(); ++j) {
    if (j % 2 == 1)
      for (std::uint64_t i = at; i < at + rle.counts[j]; ++i) {
        const std::uint64_t x = i / static_cast<std::uint64_t>(rle.height), y = i % static_cast<std::uint64_t>(rle.height);
        out[y * static_cast<std::uint64_t>(rle.width) + x] = 1;
      }
    at += rle.counts[j];
  }
  return out;
}

// maskApi.c rleToString: delta against the count two back from the third count on (i > 2, as the
// reference has it), then 5 bits a character, 0x20 = more to come, 0x10 of the last = the sign.
std::string to_string(const std::vector<std::uint32_t>& counts) {
  std::string s;
  for (size_t i = 0; i < counts.size(); ++i) {
    long long x = counts[i];
    if (i > 2) x -= static_cast<long long>(counts[i - 2]);
    bool more = true;
    while (more) {
      long long c = x & 0x1f;
      x >>= 5;  // arithmetic: a negative delta ends at -1
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      s.push_back(static_cast<char>(c + 48));
    }
  }
  return s;
}

std::vector<std::uint32_t> from_string(std::string_view text) {
  std::vector<std::uint32_t> counts;
  size_t p = 0;
  while (p < text.size()) {
    long long x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= text.size()) throw std::invalid_argument("COCO RLE: the string ends inside a count");
      const int c = static_cast<unsigned char>(text[p]) - 48;
      if (c < 0 || c > 63) throw std::invalid_argument("COCO RLE: a character outside '0'..'o' in the counts string");
      if (k > 11) throw std::invalid_argument("COCO RLE: a count longer than 60 bits in the counts string");
      x |= static_cast<long long>(c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      ++p, ++k;
      if (!more && (c & 0x10)) x |= -(1LL << (5 * k));  // sign-extend
    }
    if (counts.size() > 2) x += counts[counts.size() - 2];
    if (x < 0 || x > 0xFFFFFFFFLL) throw std::invalid_argument("COCO RLE: a run length below 0 or past 2^32 in the counts string");
    counts.push_back(static_cast<std::uint32_t>(x));
  }
  return counts;
}

bool covers_image(const Rle& rle) {
  if (rle.height < 0 || rle.width < 0) return false;
  std::uint64_t sum = 0;
  for (std::uint32_t c : rle.counts) sum += c;
  return sum == static_cast<std::uint64_t>(rle.height) * static_cast<std::uint64_t>(rle.width);
}

std::uint64_t area(const Rle& rle) {
  std::uint64_t a = 0;
  for (size_t j = 1; j < rle.counts.size(); j += 2) a += rle.counts[j];
  return a;
}

// maskApi.c rleToBbox: x from the column of each run's ends, y from their rows, the whole column
// height when a run of ones crosses into the next column.
std::array<double, 4> bbox(const Rle& rle) {
  const std::uint64_t h = static_cast<std::uint64_t>(std::max(rle.height, 1));
  std::uint64_t at = 0, xs = static_cast<std::uint64_t>(rle.width), ys = h, xe = 0, ye = 0;
  bool any = false;
  for (size_t j = 0; j < rle.counts.size(); ++j) {
    const std::uint64_t start = at;
    at += rle.counts[j];
    if (j % 2 == 0 || rle.counts[j] == 0) continue;
    const std::uint64_t last = at - 1, x0 = start / h, x1 = last / h;
    any = true;
    xs = std::min(xs, x0), xe = std::max(xe, x1);
    if (x1 > x0) ys = 0, ye = h - 1;
    else ys = std::min(ys, start % h), ye = std::max(ye, last % h);
  }
  if (!any) return {0.0, 0.0, 0.0, 0.0};
  return {static_cast<double>(xs), static_cast<double>(ys), static_cast<double>(xe - xs + 1), static_cast<double>(ye - ys + 1)};
}

std::uint64_t intersection(const Rle& a, const Rle& b) {
  // Walk both lists of runs of ones, [start, end), in order.
  size_t i = 1, j = 1;
  std::uint64_t a0 = a.counts.empty() ? 0 : a.counts[0], b0 = b.counts.empty() ? 0 : b.counts[0], both = 0;
  while (i < a.counts.size() && j < b.counts.size()) {
    const std::uint64_t a1 = a0 + a.counts[i], b1 = b0 + b.counts[j];
    const std::uint64_t lo = std::max(a0, b0), hi = std::min(a1, b1);
    if (hi > lo) both += hi - lo;
    if (a1 <= b1) {
      a0 = a1 + (i + 1 < a.counts.size() ? a.counts[i + 1] : 0);
      i += 2;
    } else {
      b0 = b1 + (j + 1 < b.counts.size() ? b.counts[j + 1] : 0);
      j += 2;
    }
  }
  return both;
}

}  // namespace crushlab::core::coco
