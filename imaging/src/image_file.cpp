#include "crushlab/imaging/image_file.hpp"

#include <fmt/format.h>
#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <new>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

// jpeglib.h needs FILE and size_t declared before it (libjpeg's own usage notes).
#include <jpeglib.h>
#include <jerror.h>

#include "crushlab/core/error.hpp"

namespace crushlab::imaging {

namespace {

enum class Kind { Png, Jpeg, Other };

Kind kind_of(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  unsigned char b[8] = {};
  in.read(reinterpret_cast<char*>(b), sizeof b);
  static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (in.gcount() == 8 && std::memcmp(b, png, 8) == 0) return Kind::Png;
  if (in.gcount() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return Kind::Jpeg;
  return Kind::Other;
}

std::string too_large(std::int64_t w, std::int64_t h) {
  return fmt::format("expected an image of at most {} pixels (16384 x 16384): its header gives {} x {}", kMaxImagePixels, w, h);
}

// libpng's reader (libpng 1.6 manual, sec. III) with its warnings made fatal: a bad CRC on an
// ancillary chunk, extra compressed data, ... Every row is read and then the chunks to IEND
// (png_read_end), so a file cut anywhere is refused. setjmp/longjmp as the manual shows: the library
// is C and must not be unwound through; what outlives the jump lives in PngState, the caller's.
struct PngState {
  char message[256];
  std::vector<unsigned char> row;
};

[[noreturn]] void png_fatal(png_structp png, png_const_charp msg) {
  PngState* st = static_cast<PngState*>(png_get_error_ptr(png));
  std::snprintf(st->message, sizeof st->message, "%s", msg ? msg : "no message");
  png_longjmp(png, 1);
}

void png_warned(png_structp png, png_const_charp msg) { png_fatal(png, msg); }

// 0: fine; 1: libpng's message in st.message; 2: too large (width, height set).
int decode_png(std::FILE* in, PngState& st, png_uint_32& width, png_uint_32& height) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &st, png_fatal, png_warned);
  if (!png) return 1;
  png_infop info = png_create_info_struct(png), end = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, &end);
    return 1;
  }
  if (!info || !end) png_error(png, "out of memory");
  png_init_io(png, in);
  // Colour-management chunks are not interpreted (OpenCV applies none of them either): a profile
  // libpng finds odd — scikit-image's page.png, "invalid rendering intent"; old Photoshop and
  // ImageMagick sRGB profiles — says nothing of damage. Their CRCs are still checked.
  static const png_byte colour_chunks[] = "iCCP\0sRGB\0cHRM\0gAMA\0";
  png_set_keep_unknown_chunks(png, PNG_HANDLE_CHUNK_NEVER, colour_chunks, 4);
  png_read_info(png, info);
  width = png_get_image_width(png, info), height = png_get_image_height(png, info);
  if (static_cast<std::int64_t>(width) * height > kMaxImagePixels) {
    png_destroy_read_struct(&png, &info, &end);
    return 2;
  }
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  try {
    st.row.resize(png_get_rowbytes(png, info));
  } catch (const std::bad_alloc&) {
    png_error(png, "out of memory for one row");
  }
  for (int pass = 0; pass < passes; ++pass)
    for (png_uint_32 y = 0; y < height; ++y) png_read_row(png, st.row.data(), nullptr);
  png_read_end(png, end);
  png_destroy_read_struct(&png, &info, &end);
  return 0;
}

using File = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

File open_file(const std::filesystem::path& file) {
  File in(std::fopen(file.string().c_str(), "rb"), &std::fclose);
  if (!in) throw InputError(file.string(), 0, "", "expected a readable file");
  return in;
}

void check_png(const std::filesystem::path& file) {
  const File in = open_file(file);
  PngState st{};
  png_uint_32 w = 0, h = 0;
  const int rc = decode_png(in.get(), st, w, h);
  if (rc == 1) throw InputError(file.string(), 0, "", fmt::format("expected a whole, undamaged PNG: libpng: {}", st.message));
  if (rc == 2) throw InputError(file.string(), 0, "", too_large(w, h));
}

// libjpeg's error manager with warnings (emit_message level -1: "Premature end of JPEG file",
// "Corrupt JPEG data: ...") made fatal, as its own example.c shows for errors (setjmp/longjmp: the
// library is C and must not be unwound through).
// Everything the jump crosses lives here, the caller's: no local of the setjmp frame changes after it.
struct JpegErrors {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
  jpeg_decompress_struct cinfo;
};

void jpeg_fatal(j_common_ptr c) {
  JpegErrors* e = reinterpret_cast<JpegErrors*>(c->err);
  e->mgr.format_message(c, e->message);
  std::longjmp(e->jump, 1);
}

void jpeg_message(j_common_ptr c, int level) {
  // A warning (levels >= 0 are trace messages), but an unknown JFIF revision, which says nothing of damage.
  if (level < 0 && c->err->msg_code != JWRN_JFIF_MAJOR) jpeg_fatal(c);
}

// 0: fine; 1: libjpeg's message in `message`; 2: too large (width, height set).
int decode_jpeg(std::FILE* in, JpegErrors& err, JDIMENSION& width, JDIMENSION& height) {
  jpeg_decompress_struct& cinfo = err.cinfo;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpeg_fatal;
  err.mgr.emit_message = jpeg_message;
  if (setjmp(err.jump)) {
    jpeg_destroy_decompress(&cinfo);  // frees the row too (libjpeg's image pool)
    return 1;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_stdio_src(&cinfo, in);
  jpeg_read_header(&cinfo, TRUE);
  width = cinfo.image_width, height = cinfo.image_height;
  if (static_cast<std::int64_t>(width) * height > kMaxImagePixels) {
    jpeg_destroy_decompress(&cinfo);
    return 2;
  }
  jpeg_start_decompress(&cinfo);
  JSAMPARRAY row = (*cinfo.mem->alloc_sarray)(reinterpret_cast<j_common_ptr>(&cinfo), JPOOL_IMAGE,
                                              cinfo.output_width * static_cast<JDIMENSION>(cinfo.output_components), 1);
  while (cinfo.output_scanline < cinfo.output_height) jpeg_read_scanlines(&cinfo, row, 1);
  jpeg_finish_decompress(&cinfo);  // reads to the EOI marker: a file cut after the last row warns here
  jpeg_destroy_decompress(&cinfo);
  return 0;
}

void check_jpeg(const std::filesystem::path& file) {
  const File in = open_file(file);
  auto err = std::make_unique<JpegErrors>();
  std::memset(err.get(), 0, sizeof(JpegErrors));
  JDIMENSION w = 0, h = 0;
  const int rc = decode_jpeg(in.get(), *err, w, h);
  if (rc == 1) throw InputError(file.string(), 0, "", fmt::format("expected a whole, undamaged JPEG: libjpeg: {}", err->message));
  if (rc == 2) throw InputError(file.string(), 0, "", too_large(w, h));
}

}  // namespace

void check_image_file(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file)) throw InputError(file.string(), 0, "", "expected an image file");
  switch (kind_of(file)) {
    case Kind::Png: check_png(file); break;
    case Kind::Jpeg: check_jpeg(file); break;
    case Kind::Other:
      if (!cv::haveImageReader(file.string()))
        throw InputError(file.string(), 0, "", "expected an image (PNG, JPEG, TIFF, BMP, ...): its content is no image format OpenCV reads");
      break;
  }
}

cv::Mat read_image_file(const std::filesystem::path& file, int imread_flags) {
  check_image_file(file);
  cv::Mat m;
  try {
    m = cv::imread(file.string(), imread_flags);
  } catch (const cv::Exception& e) {  // e.g. a TIFF or BMP header over OpenCV's size limit
    throw InputError(file.string(), 0, "", fmt::format("expected an image OpenCV can decode: {}", e.err));
  }
  if (m.empty()) throw InputError(file.string(), 0, "", "expected a readable image: its decoder failed (truncated or damaged?)");
  if (static_cast<std::int64_t>(m.cols) * m.rows > kMaxImagePixels) throw InputError(file.string(), 0, "", too_large(m.cols, m.rows));
  return m;
}

}  // namespace crushlab::imaging
