#include "crushlab/imaging/size_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <cstring>
#include <optional>

#include "crushlab/core/error.hpp"
#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/gnuplot.hpp"
#include "crushlab/core/run_dir.hpp"
#include "crushlab/imaging/image_file.hpp"

namespace crushlab::imaging {

namespace {

struct Footage {
  std::vector<cv::Mat> frames;
  std::vector<double> times_s;
  std::vector<std::string> names;
  bool timed = false;  // times from the frames' truth files or a frame rate
  cv::Mat background;
};

std::string plain_name(std::string s) {  // a frame's name inside a gnuplot string
  std::replace_if(s.begin(), s.end(), [](char c) { return c == '\'' || c == '\\' || static_cast<unsigned char>(c) < 32; }, '_');
  return s;
}

bool is_image(const std::filesystem::path& p) {  // by name: which files of a folder are frames
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".tif" || e == ".tiff" || e == ".bmp";
}

// By content: OpenCV's decoders recognise the file's signature (cv::haveImageReader reads it).
bool image_content(const std::filesystem::path& p) { return cv::haveImageReader(p.string()); }

// A video container by its signature: AVI (RIFF....AVI ), MP4/MOV (....ftyp, or moov/mdat/wide),
// Matroska/WebM (EBML 1A 45 DF A3), MPEG program or elementary stream (00 00 01 BA / B3).
bool video_content(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  unsigned char b[12] = {};
  if (!in.read(reinterpret_cast<char*>(b), sizeof b)) return false;
  const auto at = [&](int k, const char* t) { return std::memcmp(b + k, t, std::strlen(t)) == 0; };
  return (at(0, "RIFF") && at(8, "AVI ")) || at(4, "ftyp") || at(4, "moov") || at(4, "mdat") || at(4, "wide") ||
         (b[0] == 0x1A && b[1] == 0x45 && b[2] == 0xDF && b[3] == 0xA3) || (b[0] == 0 && b[1] == 0 && b[2] == 1 && (b[3] == 0xBA || b[3] == 0xB3));
}

cv::Mat read_image(const std::filesystem::path& p) {
  const cv::Mat m = read_image_file(p, cv::IMREAD_UNCHANGED);
  if ((m.depth() != CV_8U && m.depth() != CV_16U) || (m.channels() != 1 && m.channels() != 3 && m.channels() != 4))
    throw InputError(p.string(), 0, "", fmt::format("expected an 8- or 16-bit image with 1, 3 or 4 channels, got depth {} with {} channels "
                                                    "(convert float or 2-channel images first)", m.depth(), m.channels()));
  return m;
}

// A frame's time from its truth file (render's frame_NNNN.json): absent -> nullopt; junk is refused.
std::optional<double> truth_time(const std::filesystem::path& truth) {
  if (!std::filesystem::exists(truth)) return std::nullopt;
  std::ifstream in(truth);
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(truth.string(), 0, "", "expected the frame's truth file (JSON object), found no valid JSON");
  if (!j.contains("time_s")) return std::nullopt;
  if (!j["time_s"].is_number() || !std::isfinite(j["time_s"].get<double>()))
    throw InputError(truth.string(), 0, "time_s", "expected a finite number (s)");
  return j["time_s"].get<double>();
}

Footage load_footage(const SizeOptions& opt) {
  Footage f;
  namespace fs = std::filesystem;
  if (!fs::exists(opt.input)) throw InputError(opt.input.string(), 0, "", "expected a folder of frames, a video or an image");
  if (fs::is_directory(opt.input)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(opt.input))
      if (is_image(e.path()) && e.path().filename().string().rfind("frame_", 0) == 0) files.push_back(e.path());
    if (files.empty())
      for (const auto& e : fs::directory_iterator(opt.input))
        if (is_image(e.path()) && e.path().stem() != "background") files.push_back(e.path());
    std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {  // frame_9999 before frame_10000
      const std::string x = a.filename().string(), y = b.filename().string();
      return x.size() != y.size() ? x.size() < y.size() : x < y;
    });
    if (files.empty()) throw InputError(opt.input.string(), 0, "", "expected frame_NNNN.png (or other images) in the folder");
    f.timed = true;
    for (size_t i = 0; i < files.size(); ++i) {
      f.frames.push_back(read_image(files[i]));
      f.names.push_back(files[i].stem().string());
      auto truth = files[i];
      truth.replace_extension(".json");
      double t = opt.fps > 0.0 ? static_cast<double>(i) / opt.fps : static_cast<double>(i);
      if (const std::optional<double> tt = truth_time(truth)) t = *tt;
      else if (opt.fps <= 0.0) f.timed = false;
      f.times_s.push_back(t);
    }
    const auto bg = opt.input / "background.png";
    if (opt.background.empty() && fs::exists(bg)) f.background = read_image(bg);
  } else if (image_content(opt.input)) {
    f.frames.push_back(read_image(opt.input));
    f.names.push_back(opt.input.stem().string());
    f.times_s.push_back(0.0);
  } else if (is_image(opt.input)) {
    read_image(opt.input);  // named as an image, is none: refused with why
  } else {
    if (!opt.video && !video_content(opt.input))
      throw InputError(opt.input.string(), 0, "", "expected a folder of frames, an image (PNG, JPEG, TIFF, BMP) or a video (AVI, MP4/MOV, MKV/WebM, MPEG) by content; "
                                                  "pass --video to read it as another video format");
    cv::VideoCapture cap(opt.input.string());
    if (!cap.isOpened()) throw InputError(opt.input.string(), 0, "", "expected a video OpenCV can read (or a folder of frames, or an image)");
    cv::Mat m;
    for (int i = 0; cap.read(m); ++i) {
      f.frames.push_back(m.clone());
      f.names.push_back(fmt::format("frame_{:04d}", i));
      f.times_s.push_back(opt.fps > 0.0 ? i / opt.fps : static_cast<double>(i));
    }
    f.timed = opt.fps > 0.0;
    if (f.frames.empty()) throw InputError(opt.input.string(), 0, "", "expected a video with frames");
  }
  if (!opt.background.empty()) f.background = read_image(opt.background);
  if (!f.background.empty())
    for (size_t i = 0; i < f.frames.size(); ++i)
      if (f.frames[i].size() != f.background.size())
        throw InputError(opt.background.empty() ? (opt.input / "background.png").string() : opt.background.string(), 0, "",
                         fmt::format("expected a background of the frames' size: {} x {} against {}'s {} x {}", f.background.cols, f.background.rows,
                                     f.names[i], f.frames[i].cols, f.frames[i].rows));
  return f;
}

// ImageJ's Analyze Particles columns first, named and defined as ImageJ's (Area mm^2, lengths mm,
// angles in degrees counter-clockwise from the image's x axis as seen; sizing.hpp), then crushlab's own.
std::string sizes_csv_header() {
  return "frame,id,Area,Perim.,Major,Minor,Angle,Circ.,Feret,FeretAngle,MinFeret,AR,Round,Solidity,"
         "area_px,centroid_x_px,centroid_y_px,ecd_mm,sieve_mm,volume_mm3,mass_kg,touches_edge\n";
}

std::string sizes_csv_rows(const std::string& frame, const std::vector<Particle>& ps) {
  std::string s;
  for (const auto& q : ps)
    s += fmt::format("{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.6f},{:.9g},{:.9g},{:.6f},{:.9g},{:.9g},{:.9g},{:.9g},{},{:.4f},{:.4f},{:.6g},{:.6g},{:.6g},{:.6g},{}\n",
                     frame, q.id, q.area_mm2, q.perimeter_mm, q.major_mm, q.minor_mm, q.ellipse_angle_deg, q.circularity, q.feret_max_mm,
                     q.feret_angle_deg, q.feret_min_mm, q.aspect_ratio, q.roundness, q.solidity, q.area_px, q.centroid_px.x, q.centroid_px.y, q.ecd_mm,
                     q.sieve_mm, q.volume_mm3, q.mass_kg, q.touches_edge ? 1 : 0);
  return s;
}

}  // namespace

PlaneScale make_scale(const CameraModel& cam, const SizeOptions& opt) {
  if (opt.mm_per_px) return PlaneScale::uniform(*opt.mm_per_px);
  if (opt.plane_normal) return PlaneScale::on_plane(cam, opt.plane_point, *opt.plane_normal);
  return PlaneScale::facing_camera(cam, opt.plane_point);
}

nlohmann::json size_command(const SizeOptions& opt, SizingResult* psd_out) {
  cv::setNumThreads(std::max(1, opt.threads));
  const SizingParams sp = opt.sizing_file.empty() ? SizingParams{} : load_sizing_params(opt.sizing_file);
  CameraModel cam;
  if (!opt.calib.empty()) cam = CameraModel::load(opt.calib);
  else if (!opt.mm_per_px) throw InputError("--calib", 0, "", "expected a camera file (--calib) or a scale (--scale-mm-per-px)");
  const PlaneScale scale = make_scale(cam, opt);
  const Footage f = load_footage(opt);
  core::prepare_out_dir(opt.out_dir, opt.replace_outputs);

  std::string csv = sizes_csv_header();
  nlohmann::json frames = nlohmann::json::array();
  const int psd_frame = opt.psd_frame >= 0 ? std::min<int>(opt.psd_frame, static_cast<int>(f.frames.size()) - 1)
                                            : static_cast<int>(f.frames.size()) - 1;
  SizingResult psd_sizes;
  for (size_t i = 0; i < f.frames.size(); ++i) {
    SizingResult r = size_particles(f.frames[i], f.background, scale, sp);
    csv += sizes_csv_rows(f.names[i], r.particles);
    const cv::Mat overlay = draw_overlay(f.frames[i], r);
    const auto write_png = [&](const std::string& name, const cv::Mat& m) {
      std::vector<unsigned char> png;
      cv::imencode(".png", m, png);
      write_file_atomic(opt.out_dir / name, std::string(png.begin(), png.end()));
    };
    write_png(fmt::format("overlay_{:04d}.png", i), overlay);
    if (std::max(overlay.cols, overlay.rows) > 2000) write_png(fmt::format("overlay_{:04d}_preview.png", i), overlay_preview(overlay));
    const cv::Mat ids = label_image(r);  // 16-bit PNG, or a 32-bit TIFF above 65,535 particles
    if (ids.depth() == CV_16U) {
      write_png(fmt::format("labels_{:04d}.png", i), ids);
    } else {
      std::vector<unsigned char> tif;
      cv::imencode(".tiff", ids, tif);
      write_file_atomic(opt.out_dir / fmt::format("labels_{:04d}.tif", i), std::string(tif.begin(), tif.end()));
    }
    frames.push_back({{"frame", f.names[i]}, {"time_s", f.times_s[i]}, {"fragments", r.particles.size()}, {"threshold_dn", r.threshold_dn}});
    if (!r.no_object.empty()) frames.back()["no_object"] = r.no_object;
    frames.back()["polarity"] = r.polarity;
    if (!r.seams.empty()) frames.back()["seams"] = r.seams;
    if (!r.warning.empty()) frames.back()["warning"] = r.warning;
    if (static_cast<int>(i) == psd_frame) psd_sizes = std::move(r);
  }
  write_file_atomic(opt.out_dir / "sizes.csv", csv);

  const Psd psd = particle_psd(psd_sizes.particles, sp.sieve_mm, opt.feed_mass_kg);
  std::string pcsv = "sieve_mm,retained_kg,retained_fraction,cumulative_passing\n";
  for (size_t k = 0; k < psd.sieve_mm.size(); ++k)
    pcsv += fmt::format("{},{:.6g},{:.6g},{:.6g}\n", psd.sieve_mm[k], psd.retained_kg[k], psd.retained_fraction[k], psd.cumulative_passing[k]);
  pcsv += fmt::format("undetected,{:.6g},{:.6g},\n", psd.undetected_kg, psd.total_kg > 0.0 ? psd.undetected_kg / psd.total_kg : 0.0);
  write_file_atomic(opt.out_dir / "psd.csv", pcsv);
  // The PSD as a plot (gnuplot, core/gnuplot.hpp): cumulative passing against the sieve size.
  write_file_atomic(opt.out_dir / "psd.gp",
                    "set terminal pngcairo size 900,600 font ',12'\nset output 'psd.png'\nset datafile separator ','\nset logscale x\n"
                    "set xlabel 'sieve size (mm)'\nset ylabel 'cumulative passing (mass %)'\nset yrange [0:100]\nset grid\nset key off\n"
                    "set title 'PSD of " + plain_name(f.names[psd_frame]) + " (crushlab size)'\n"
                    "plot 'psd.csv' every ::1 using ($1 > 0 ? $1 : 1/0):($4 * 100) with linespoints lw 2 pt 7\n");
  const bool plotted = core::draw_gnuplot(opt.out_dir, "psd");

  nlohmann::json vel = {{"schema", 1}, {"measured", false}};
  if (f.frames.size() >= 2 && f.timed) {
    VelocityParams vp = opt.velocity;
    if (opt.sphere && !opt.mm_per_px) vp.sphere_focal_px = std::sqrt(cam.K(0, 0) * cam.K(1, 1));
    const VelocityResult v = measure_velocity(f.frames, f.times_s, f.background, scale, vp);
    vel["measured"] = v.measured;
    if (!v.measured) vel["reason"] = v.reason;
    else {
      vel["velocity_mps"] = v.velocity_mps;
      vel["uncertainty_mps"] = v.uncertainty_mps;
      vel["method"] = "least squares over the free-flight frames";
      if (v.frame_a >= 0 && v.frame_b >= 0)
        vel["two_point"] = {{"velocity_mps", v.two_point_mps}, {"uncertainty_mps", v.two_point_uncertainty_mps},
                            {"frame_a", f.names[v.frame_a]}, {"frame_b", f.names[v.frame_b]}};
      if (v.gates_measured)
        vel["gates"] = {{"velocity_mps", v.gate_mps}, {"row_a_px", vp.gate_a_px}, {"row_b_px", vp.gate_b_px}, {"t_a_s", v.gate_t_a_s},
                        {"t_b_s", v.gate_t_b_s}};
      vel["centroid_noise_px"] = v.centroid_noise_px;
      vel["sphere_perspective_factor"] = v.perspective_factor;
      vel["direction_in_plane"] = {v.direction.x, v.direction.y};
      nlohmann::json tr = nlohmann::json::array();
      for (const auto& t : v.track)
        tr.push_back({{"frame", f.names[t.frame]}, {"t_s", t.t_s}, {"centroid_px", {t.centroid_px.x, t.centroid_px.y}},
                      {"position_m", {t.position_m.x, t.position_m.y}}, {"area_px", t.area_px}});
      vel["track"] = tr;
    }
  } else {
    vel["reason"] = f.frames.size() < 2 ? "one image: no velocity" : "frame times unknown: give --fps or frame_NNNN.json";
  }
  write_json_atomic(opt.out_dir / "velocity.json", vel);

  nlohmann::json summary = {{"schema", 1},
                            {"input", opt.input.string()},
                            {"frames", frames},
                            {"psd_frame", f.names[psd_frame]},
                            {"psd", {{"sieve_mm", psd.sieve_mm}, {"retained_fraction", psd.retained_fraction},
                                     {"detected_kg", psd.detected_kg}, {"undetected_kg", psd.undetected_kg}, {"total_kg", psd.total_kg}}},
                            {"velocity", vel},
                            {"psd_plot", plotted ? "psd.png" : ""},
                            {"outputs", {"sizes.csv (ImageJ's Analyze Particles columns, then crushlab's)", "psd.csv", plotted ? "psd.png" : "psd.gp (gnuplot missing)",
                                         "velocity.json", "overlay_NNNN.png (and _preview.png above 2,000 px)",
                                         "labels_NNNN.png (16-bit particle ids; .tif, 32-bit, above 65,535)"}}};
  write_json_atomic(opt.out_dir / "size.json", summary);
  if (psd_out) *psd_out = std::move(psd_sizes);
  return summary;
}

}  // namespace crushlab::imaging
