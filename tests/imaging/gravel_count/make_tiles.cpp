// The tiles of a manual count (README.md beside this file): tile (row, col) of 128 x 128 px shown 5x
// enlarged with a 16 px margin of dimmed context, its border red, a yellow grid of 32 px cells inside.
// Usage: crushlab_count_tiles IMAGE OUT_DIR  (writes OUT_DIR/tile_r<row>_c<col>.png)
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: crushlab_count_tiles IMAGE OUT_DIR\n");
    return 2;
  }
  const cv::Mat grey = cv::imread(argv[1], cv::IMREAD_GRAYSCALE);
  if (grey.empty()) {
    std::fprintf(stderr, "crushlab_count_tiles: %s: not an image OpenCV reads\n", argv[1]);
    return 2;
  }
  constexpr int kTilePx = 128, kMarginPx = 16, kScale = 5;
  std::filesystem::create_directories(argv[2]);
  cv::Mat padded;
  cv::copyMakeBorder(grey, padded, kMarginPx, kMarginPx, kMarginPx, kMarginPx, cv::BORDER_CONSTANT, 0);
  for (int row = 0; row < grey.rows / kTilePx; ++row)
    for (int col = 0; col < grey.cols / kTilePx; ++col) {
      const cv::Rect window(col * kTilePx, row * kTilePx, kTilePx + 2 * kMarginPx, kTilePx + 2 * kMarginPx);
      const cv::Rect inside(kMarginPx, kMarginPx, kTilePx, kTilePx);
      cv::Mat shown = padded(window) * 0.55, big, colour;
      padded(window)(inside).copyTo(shown(inside));
      cv::resize(shown, big, {}, kScale, kScale, cv::INTER_LINEAR);
      cv::cvtColor(big, colour, cv::COLOR_GRAY2BGR);
      const int lo = kMarginPx * kScale, hi = (kMarginPx + kTilePx) * kScale;
      for (int k = 1; k < 4; ++k) {
        const int at = (kMarginPx + k * kTilePx / 4) * kScale;
        cv::line(colour, {at, lo}, {at, hi}, {0, 220, 255}, 1);
        cv::line(colour, {lo, at}, {hi, at}, {0, 220, 255}, 1);
      }
      cv::rectangle(colour, {lo, lo}, {hi, hi}, {0, 0, 255}, 2);
      const std::string out = std::string(argv[2]) + "/tile_r" + std::to_string(row) + "_c" + std::to_string(col) + ".png";
      if (!cv::imwrite(out, colour)) {
        std::fprintf(stderr, "crushlab_count_tiles: %s: could not be written\n", out.c_str());
        return 1;
      }
    }
  return 0;
}
