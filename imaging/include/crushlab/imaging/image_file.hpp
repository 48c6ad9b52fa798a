#pragma once
// Reading an image file with no silent wrong answer. OpenCV's imread decodes a JPEG cut short with
// a grey fill (libjpeg's warning "Premature end of JPEG file" goes to stderr, the pixels look
// valid), and refuses an oversized header with a raw assertion. Here a PNG or JPEG is first decoded
// whole by its reference library (libpng 1.6's sequential reader to IEND, libjpeg-turbo to EOI),
// every warning of theirs an error (PNG colour-profile chunks are not interpreted, only CRC-checked,
// and libjpeg's unknown JFIF revision passes: neither says anything of damage), and its header's size checked against kMaxImagePixels before any pixel is
// decoded; then OpenCV reads it. Other formats (TIFF, BMP, WebP, ...) go to OpenCV alone, with its
// exceptions turned into the same one-line error.
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>

namespace crushlab::imaging {

// The largest image read: 2^28 pixels (16384 x 16384), below OpenCV's own limit of 2^30.
inline constexpr std::int64_t kMaxImagePixels = std::int64_t{1} << 28;

// Throws InputError (file named, what was expected, the decoder's own message) for a file that is
// no image, is truncated or damaged (any libpng/libjpeg warning), or is larger than kMaxImagePixels.
void check_image_file(const std::filesystem::path& file);

// check_image_file, then cv::imread(file, imread_flags); an empty result is an InputError too.
cv::Mat read_image_file(const std::filesystem::path& file, int imread_flags);

}  // namespace crushlab::imaging
