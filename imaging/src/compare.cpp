#include "crushlab/imaging/compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "crushlab/core/error.hpp"
#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/run_dir.hpp"
#include "crushlab/core/gnuplot.hpp"
#include "crushlab/imaging/image_file.hpp"

namespace crushlab::imaging {

namespace fs = std::filesystem;

double ks_distance(std::vector<double> a, std::vector<double> b) {
  if (a.empty() || b.empty()) return 1.0;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  size_t i = 0, j = 0;
  double d = 0.0;
  while (i < a.size() && j < b.size()) {
    const double x = std::min(a[i], b[j]);
    while (i < a.size() && a[i] <= x) ++i;
    while (j < b.size() && b[j] <= x) ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / a.size() - static_cast<double>(j) / b.size()));
  }
  return d;
}

namespace {

struct Sized {
  cv::Mat image;
  SizingResult r;
};

Sized size_one(const fs::path& frame, const fs::path& bg, const fs::path& calib, std::optional<double> mm, const SizingParams& sp) {
  Sized s;
  s.image = read_image_file(frame, cv::IMREAD_UNCHANGED);
  cv::Mat b;
  if (!bg.empty()) {
    b = read_image_file(bg, cv::IMREAD_UNCHANGED);
  }
  PlaneScale scale = PlaneScale::uniform(1.0);
  if (mm) scale = PlaneScale::uniform(*mm);
  else if (!calib.empty()) {
    const CameraModel cam = CameraModel::load(calib);
    scale = PlaneScale::facing_camera(cam, cv::Vec3d(0, 0, 0));
  } else {
    throw InputError(frame.string(), 0, "", "expected a scale: --scale-mm-per-px or a camera file");
  }
  s.r = size_particles(s.image, b, scale, sp);
  return s;
}

}  // namespace

nlohmann::json compare_command(const CompareOptions& opt) {
  const SizingParams sp = opt.sizing_file.empty() ? SizingParams{} : load_sizing_params(opt.sizing_file);
  const Sized a = size_one(opt.render_frame, opt.render_background, opt.render_calib, opt.render_mm_per_px ? opt.render_mm_per_px : opt.mm_per_px, sp);
  const Sized b = size_one(opt.photo, opt.photo_background, opt.photo_calib, opt.photo_mm_per_px ? opt.photo_mm_per_px : opt.mm_per_px, sp);
  core::prepare_out_dir(opt.out_dir, opt.replace_outputs);
  const Psd pa = particle_psd(a.r.particles, sp.sieve_mm), pb = particle_psd(b.r.particles, sp.sieve_mm);
  struct Desc {
    const char* name;
    double Particle::*field;
  };
  const Desc descs[] = {{"circularity", &Particle::circularity}, {"solidity", &Particle::solidity}, {"roundness", &Particle::roundness},
                        {"aspect_ratio", &Particle::aspect_ratio}, {"ecd_mm", &Particle::ecd_mm}};
  nlohmann::json ks = nlohmann::json::object();
  std::string csv = "image,id,circularity,solidity,roundness,aspect_ratio,ecd_mm,sieve_mm,mass_kg\n";
  for (const auto* s : {&a, &b})
    for (const auto& q : s->r.particles)
      csv += fmt::format("{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.5g},{:.5g},{:.5g}\n", s == &a ? "render" : "photo", q.id, q.circularity, q.solidity,
                         q.roundness, q.aspect_ratio, q.ecd_mm, q.sieve_mm, q.mass_kg);
  write_file_atomic(opt.out_dir / "descriptors.csv", csv);
  for (const auto& d : descs) {
    std::vector<double> x, y;
    for (const auto& q : a.r.particles) x.push_back(q.*(d.field));
    for (const auto& q : b.r.particles) y.push_back(q.*(d.field));
    ks[d.name] = ks_distance(x, y);
  }
  // The distributions as histograms (gnuplot), under the two overlays side by side.
  std::string gp = "set terminal pngcairo size 1200,420\nset output 'distributions.png'\nset datafile separator ','\n"
                   "set multiplot layout 1,4\nset style fill transparent solid 0.5\nset key top left\nset ylabel 'share of fragments'\n";
  const char* cols[] = {"circularity", "solidity", "roundness", "aspect_ratio"};
  for (int c = 0; c < 4; ++c) {
    const double lo = c == 3 ? 1.0 : 0.0, hi = c == 3 ? 4.0 : 1.0, w = (hi - lo) / 20.0;
    gp += fmt::format("set xlabel '{0}' noenhanced\nset xrange [{1}:{2}]\nbw={3}\nbin(x)=bw*floor(x/bw)+bw/2\n"
                      "plot 'descriptors.csv' using (strcol(1) eq 'render' ? bin(${4}) : 1/0):(1.0/{5}) smooth frequency with boxes title 'render', "
                      "'descriptors.csv' using (strcol(1) eq 'photo' ? bin(${4}) : 1/0):(1.0/{6}) smooth frequency with boxes title 'photo'\n",
                      cols[c], lo, hi, w, c + 3, std::max<size_t>(1, a.r.particles.size()), std::max<size_t>(1, b.r.particles.size()));
  }
  gp += "unset multiplot\n";
  write_file_atomic(opt.out_dir / "distributions.gp", gp);
  const bool plotted = core::draw_gnuplot(opt.out_dir, "distributions");
  cv::Mat oa = draw_overlay(a.image, a.r), ob = draw_overlay(b.image, b.r);
  const int h = 480;
  cv::resize(oa, oa, cv::Size(std::max(1, oa.cols * h / oa.rows), h), 0, 0, cv::INTER_AREA);
  cv::resize(ob, ob, cv::Size(std::max(1, ob.cols * h / ob.rows), h), 0, 0, cv::INTER_AREA);
  cv::putText(oa, "render", cv::Point(10, 30), cv::FONT_HERSHEY_SIMPLEX, 0.9, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  cv::putText(ob, "photo", cv::Point(10, 30), cv::FONT_HERSHEY_SIMPLEX, 0.9, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  cv::Mat top, sheet;
  cv::hconcat(oa, ob, top);
  sheet = top;
  if (plotted) {
    cv::Mat dist = cv::imread((opt.out_dir / "distributions.png").string(), cv::IMREAD_COLOR);
    if (!dist.empty()) {
      cv::resize(dist, dist, cv::Size(top.cols, std::max(1, dist.rows * top.cols / dist.cols)), 0, 0, cv::INTER_AREA);
      cv::vconcat(top, dist, sheet);
    }
  }
  std::vector<unsigned char> png;
  cv::imencode(".png", sheet, png);
  write_file_atomic(opt.out_dir / "compare.png", std::string(png.begin(), png.end()));
  nlohmann::json out = {{"schema", 1},
                        {"render", {{"image", opt.render_frame.string()}, {"fragments", a.r.particles.size()}, {"psd", pa.retained_fraction}}},
                        {"photo", {{"image", opt.photo.string()}, {"fragments", b.r.particles.size()}, {"psd", pb.retained_fraction}}},
                        {"sieve_mm", pa.sieve_mm},
                        {"psd_agreement", psd_agreement(pa.retained_fraction, pb.retained_fraction)},
                        {"psd_distance", 1.0 - psd_agreement(pa.retained_fraction, pb.retained_fraction)},
                        {"ks_distance", ks},
                        {"plot", "compare.png"}};
  write_json_atomic(opt.out_dir / "compare.json", out);
  return out;
}

}  // namespace crushlab::imaging
