#include "crushlab/core/gnuplot.hpp"
#include "crushlab/core/run_dir.hpp"
#include "crushlab/lab/validate_sizing.hpp"
#include "crushlab/lab/score.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <unordered_map>

#include "crushlab/imaging.hpp"
#include "crushlab/render.hpp"
#include "crushlab/sim.hpp"

namespace crushlab::lab {

namespace fs = std::filesystem;

namespace {

using imaging::kLabSieveMm;  // the lab sizes optically above this sieve, sieves below

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  return nlohmann::json::parse(in);
}

render::CameraRig adjusted(const fs::path& file, const ValidateOptions& o, bool flight) {
  render::CameraRig rig = render::load_camera_rig(file);
  if (flight && o.exposure_s >= 0.0) rig.exposure_s = o.exposure_s;
  if (o.read_noise_e >= 0.0) {
    rig.sensor.noise = o.read_noise_e > 0.0;  // 0: a noiseless sensor
    rig.sensor.read_noise_e = o.read_noise_e;
  }
  if (o.resolution_px > 0) rig = render::with_resolution(rig, o.resolution_px, o.resolution_px);
  return rig;
}

struct Match {
  int det = 0, truth = 0;
  double iou = 0.0;
};

// Greedy one-to-one matching of detections to truth fragments by intersection over union.
std::vector<Match> match_by_iou(const cv::Mat& det, const cv::Mat& truth, std::map<int, long>& det_area, std::map<int, long>& truth_area) {
  std::unordered_map<long long, long> overlap;
  for (int y = 0; y < det.rows; ++y) {
    const int* d = det.ptr<int>(y);
    const std::uint16_t* t = truth.ptr<std::uint16_t>(y);
    for (int x = 0; x < det.cols; ++x) {
      if (d[x] > 0) ++det_area[d[x]];
      if (t[x] > 0) ++truth_area[t[x]];
      if (d[x] > 0 && t[x] > 0) ++overlap[(static_cast<long long>(d[x]) << 20) | t[x]];
    }
  }
  std::vector<Match> cand;
  for (const auto& [key, n] : overlap) {
    const int d = static_cast<int>(key >> 20), t = static_cast<int>(key & 0xFFFFF);
    const double iou = static_cast<double>(n) / static_cast<double>(det_area[d] + truth_area[t] - n);
    if (iou >= 0.5) cand.push_back({d, t, iou});
  }
  std::sort(cand.begin(), cand.end(), [](const Match& a, const Match& b) {
    return a.iou != b.iou ? a.iou > b.iou : (a.det != b.det ? a.det < b.det : a.truth < b.truth);
  });
  std::map<int, bool> used_d, used_t;
  std::vector<Match> out;
  for (const auto& m : cand) {
    if (used_d[m.det] || used_t[m.truth]) continue;
    used_d[m.det] = used_t[m.truth] = true;
    out.push_back(m);
  }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// One tray photo rendered, sized and matched against its truth mask (IoU >= 0.5).
struct TrayScore {
  nlohmann::json truth;
  imaging::SizingResult det;
  std::vector<imaging::Particle> truth_particles;
  double feed_kg = 0.0;
  size_t in_view = 0, matched = 0;
  std::vector<double> size_err, mass_err;
  nlohmann::json coco;  // COCO's mask AP of the detections against the truth mask (score.hpp)
};

// COCO's scores of a label image against the truth mask: every detection scores 1 (label order).
nlohmann::json coco_scores(const cv::Mat& labels32, const cv::Mat& truth16) {
  double hi = 0.0;
  cv::minMaxLoc(labels32, nullptr, &hi);
  if (hi > 65535) return nullptr;
  cv::Mat det16;
  labels32.convertTo(det16, CV_16U);
  const auto instances = [](const cv::Mat& m) { return label_instances(m.ptr<std::uint16_t>(), m.rows, m.cols, 1, 1); };
  const CocoScore c = coco_evaluate(instances(truth16), instances(det16));
  return {{"ap", c.ap}, {"ap50", c.ap50}, {"ap75", c.ap75}, {"ar", c.ar},
          {"definition", "COCOeval mask AP@[.5:.95], AP50, AP75, AR, every detection counted (crushlab score)"}};
}

TrayScore score_tray(const render::RenderRunOptions& to, const fs::path& size_dir, const fs::path& matches_csv, const ValidateOptions& opt) {
  render::render_run(to);
  TrayScore ts;
  ts.truth = read_json(to.out_dir / "tray.json");
  std::map<int, const nlohmann::json*> by_id;
  for (const auto& f : ts.truth["fragments"]) {
    ts.feed_kg += f["mass_kg"].get<double>();
    by_id[f["id"].get<int>()] = &f;
    imaging::Particle q;
    q.sieve_mm = 1e3 * f["sieve_size_m"].get<double>();
    q.mass_kg = f["mass_kg"].get<double>();
    ts.truth_particles.push_back(q);
  }
  ts.det = imaging::size_tray_photo(to.out_dir / "tray.png", size_dir, opt.sizing_file, opt.threads, ts.feed_kg);
  const cv::Mat truth_mask = cv::imread((to.out_dir / "tray_mask.png").string(), cv::IMREAD_UNCHANGED);
  if (truth_mask.type() != CV_16UC1 || truth_mask.size() != ts.det.labels.size())
    throw std::runtime_error("validate-sizing: the truth mask is not a 16-bit image of the photo's size");
  std::map<int, long> det_area, truth_area;
  const std::vector<Match> matches = match_by_iou(ts.det.labels, truth_mask, det_area, truth_area);
  std::string mcsv = "detection,truth_id,iou,sieve_measured_mm,sieve_true_mm,mass_measured_kg,mass_true_kg\n";
  for (const auto& m : matches) {
    const imaging::Particle& q = ts.det.particles[m.det - 1];
    const nlohmann::json& f = *by_id.at(m.truth);
    const double st = 1e3 * f["sieve_size_m"].get<double>(), mt = f["mass_kg"].get<double>();
    ts.size_err.push_back(std::abs(q.sieve_mm - st) / st);
    ts.mass_err.push_back(std::abs(q.mass_kg - mt) / mt);
    mcsv += fmt::format("{},{},{:.4f},{:.5g},{:.5g},{:.5g},{:.5g}\n", m.det, m.truth, m.iou, q.sieve_mm, st, q.mass_kg, mt);
  }
  write_file_atomic(matches_csv, mcsv);
  ts.in_view = truth_area.size();
  ts.matched = matches.size();
  ts.coco = coco_scores(ts.det.labels, truth_mask);
  return ts;
}

// psd_agreement_image_only: the photo's PSD (mass it did not detect as a class of its own) against the truth's.
double image_only_agreement(const imaging::Psd& truth, const imaging::Psd& image) {
  std::vector<double> image_w = image.retained_fraction, truth_w = truth.retained_fraction;
  image_w.push_back(image.total_kg > 0.0 ? image.undetected_kg / image.total_kg : 0.0);
  truth_w.push_back(0.0);
  return imaging::psd_agreement(image_w, truth_w);
}

// psd_agreement_image_relative: the photo's classes as shares of the mass it estimated, against the
// truth — how well it shapes the PSD, whatever the bias of its total (photo_mass_fraction).
double image_relative_agreement(const imaging::Psd& truth, const imaging::Psd& image) {
  if (!(image.detected_kg > 0.0)) return 0.0;
  std::vector<double> w = image.retained_kg;
  for (double& x : w) x /= image.detected_kg;
  return imaging::psd_agreement(w, truth.retained_fraction);
}

// The photo-only PSD's scores of one tray (validate_sizing.hpp), for validation.json.
nlohmann::json photo_psd_scores(const imaging::Psd& truth, const imaging::Psd& image, double feed_kg) {
  return {{"psd_agreement_image_only", image_only_agreement(truth, image)},
          {"photo_mass_fraction", feed_kg > 0.0 ? image.detected_kg / feed_kg : 0.0},
          {"psd_agreement_image_relative", image_relative_agreement(truth, image)}};
}

double recall(const TrayScore& t) { return t.in_view > 0 ? static_cast<double>(t.matched) / static_cast<double>(t.in_view) : 0.0; }
double precision(const TrayScore& t) {
  return t.det.particles.empty() ? 0.0 : static_cast<double>(t.matched) / static_cast<double>(t.det.particles.size());
}

}  // namespace

nlohmann::json validate_sizing(const ValidateOptions& opt) {
  core::require_complete_run(opt.run_dir);
  const sim::Scenario s = sim::load_scenario(opt.run_dir / "scenario.yaml");
  const Eigen::Vector3d c = s.particle.centre_m;
  const imaging::SizingParams sp = opt.sizing_file.empty() ? imaging::SizingParams{} : imaging::load_sizing_params(opt.sizing_file);
  core::prepare_out_dir(opt.out_dir, opt.replace_outputs);

  // Flight footage: free flight up to contact at the camera's frame rate.
  render::RenderRunOptions fo;
  fo.run_dir = opt.run_dir;
  fo.out_dir = opt.out_dir / "flight";
  fo.rig = adjusted(opt.flight_camera, opt, true);
  fo.fps = fo.rig->fps;
  fo.to_us = 0.0;
  fo.look = opt.look;
  fo.threads = opt.threads;
  render::render_run(fo);
  // The launch axis is the rig's known geometry.
  const imaging::FlightVelocity vel =
      imaging::measure_flight(fo.out_dir, opt.out_dir / "flight_size", opt.sizing_file, opt.threads, cv::Vec3d(c.x(), c.y(), c.z()));
  double v_true = 0.0;
  int n_true = 0;
  if (vel.measured)
    for (const auto& t : vel.track) {
      const auto j = read_json(fo.out_dir / (t["frame"].get<std::string>() + ".json"));
      for (const auto& f : j["fragments"])
        if (f["id"] == 1) {
          const auto& u = f["velocity_m_s"];
          v_true += std::sqrt(u[0].get<double>() * u[0].get<double>() + u[1].get<double>() * u[1].get<double>() + u[2].get<double>() * u[2].get<double>());
          ++n_true;
        }
    }
  if (n_true > 0) v_true /= n_true;
  const double v_meas = vel.measured ? vel.velocity_mps : 0.0;

  // Tray photo: sizes, matched against the truth mask.
  render::RenderRunOptions to;
  to.run_dir = opt.run_dir;
  to.out_dir = opt.out_dir / "tray";
  to.rig = adjusted(opt.tray_camera, opt, false);
  to.scene = "tray";
  to.look = opt.look;
  to.layout = opt.layout;
  to.threads = opt.threads;
  const TrayScore tray = score_tray(to, opt.out_dir / "tray_size", opt.out_dir / "matches.csv", opt);
  const nlohmann::json& truth = tray.truth;
  const imaging::SizingResult& det = tray.det;
  const std::vector<imaging::Particle>& truth_particles = tray.truth_particles;
  const double feed_kg = tray.feed_kg;
  // The second layout: the same fragments poured onto a tray and settled as a pile, scored alone.
  nlohmann::json scattered_json;
  if (opt.score_scattered && opt.layout != "scattered") {
    render::RenderRunOptions so = to;
    so.out_dir = opt.out_dir / "tray_scattered";
    so.layout = "scattered";
    const TrayScore sc = score_tray(so, opt.out_dir / "tray_scattered_size", opt.out_dir / "matches_scattered.csv", opt);
    int leaning = 0;
    for (const auto& f : sc.truth["fragments"]) leaning += f["settle"].value("fragments_touching", 0) > 0 ? 1 : 0;
    const imaging::Psd st = imaging::particle_psd(sc.truth_particles, sp.sieve_mm);
    const imaging::Psd si = imaging::particle_psd(sc.det.particles, sp.sieve_mm, sc.feed_kg);
    scattered_json = {{"count_recall", recall(sc)}, {"count_precision", precision(sc)}, {"fragments_true", sc.in_view},
                      {"fragments_detected", sc.det.particles.size()}, {"fragments_matched", sc.matched},
                      {"fragments_touching_another", leaning}, {"median_size_rel_error", median(sc.size_err)},
                      {"median_mass_rel_error", median(sc.mass_err)},
                      {"pile", sc.truth["pile"]}, {"coco", sc.coco},
                      {"files", {{"tray", "tray_scattered/"}, {"tray_size", "tray_scattered_size/"}, {"matches", "matches_scattered.csv"}}}};
    scattered_json.update(photo_psd_scores(st, si, sc.feed_kg));
  }

  // PSDs on the sieve series: truth (DEM) and the photo alone (undetected mass as its own class).
  const imaging::Psd pt = imaging::particle_psd(truth_particles, sp.sieve_mm);
  const imaging::Psd pi = imaging::particle_psd(det.particles, sp.sieve_mm, feed_kg);
  // The lab's way: the 4.75 mm sieve keeps the coarse fraction, which is weighed and photographed on
  // a tray of its own; the photo splits the weighed mass over the classes by its fragments' measured
  // sieve sizes and masses; the sieves weigh the finer classes (here from the truth).
  double coarse_kg = 0.0;
  for (const auto& q : truth_particles)
    if (imaging::retained_on_lab_sieve(q.sieve_mm)) coarse_kg += q.mass_kg;
  const std::vector<double> apertures(pt.sieve_mm.begin(), pt.sieve_mm.end() - 1);  // without the pan
  std::vector<double> lab = imaging::lab_psd_kg(apertures, pt.retained_kg, 0.0, {});  // the sieves' classes; the coarse ones below
  nlohmann::json coarse_json = {{"fragments_true", 0}, {"fragments_detected", 0}, {"mass_weighed_kg", coarse_kg}};
  if (coarse_kg > 0.0) {
    render::RenderRunOptions co = to;
    co.out_dir = opt.out_dir / "tray_coarse";
    co.min_sieve_mm = kLabSieveMm;
    render::render_run(co);
    const imaging::SizingResult cdet = imaging::size_tray_photo(co.out_dir / "tray.png", opt.out_dir / "tray_coarse_size", opt.sizing_file, opt.threads);
    const imaging::Psd pc = imaging::particle_psd(cdet.particles, sp.sieve_mm);
    lab = imaging::lab_psd_kg(apertures, pt.retained_kg, coarse_kg, cdet.particles);
    coarse_json = {{"fragments_true", read_json(co.out_dir / "tray.json")["fragments"].size()}, {"fragments_detected", cdet.particles.size()},
                   {"mass_weighed_kg", coarse_kg}, {"mass_estimated_from_photo_kg", pc.detected_kg}};
  }
  lab = imaging::mass_shares(lab);
  const size_t in_view = tray.in_view;
  nlohmann::json out = {
      {"schema", 1},
      {"run", opt.run_dir.string()},
      {"look", opt.look},
      {"velocity_rel_error", n_true > 0 && v_true > 0.0 ? std::abs(v_meas - v_true) / v_true : 1.0},
      {"velocity_measured_mps", v_meas},
      {"velocity_uncertainty_mps", vel.uncertainty_mps},
      {"velocity_true_mps", v_true},
      {"velocity_frames", vel.track.size()},
      {"layout", opt.layout},
      {"count_recall", recall(tray)},
      {"count_precision", precision(tray)},
      {"fragments_true", in_view},
      {"fragments_detected", det.particles.size()},
      {"fragments_matched", tray.matched},
      {"median_size_rel_error", median(tray.size_err)},
      {"median_mass_rel_error", median(tray.mass_err)},
      {"coco", tray.coco},
      {"psd_agreement", imaging::psd_agreement(lab, pt.retained_fraction)},
      {"psd_note", coarse_kg <= 0.0 ? "no fragment is retained on the 4.75 mm sieve: psd_agreement then compares sieve-weighed fines with themselves; "
                                      "psd_agreement_image_only is the photo's own score"
                                    : "the coarse fraction (retained on 4.75 mm) weighed and photographed on its own tray, split over its classes by the photo; "
                                      "finer classes from the truth, as the lab sieves them"},
      {"coarse_fraction", coarse_json},
      {"psd",
       {{"sieve_mm", pt.sieve_mm}, {"truth", pt.retained_fraction}, {"lab", lab}, {"image", pi.retained_fraction},
        {"image_undetected", pi.total_kg > 0.0 ? pi.undetected_kg / pi.total_kg : 0.0}}},
      {"mm_per_px_tray", truth["mm_per_px_at_tray"]},
      {"files", {{"flight", "flight/"}, {"flight_size", "flight_size/"}, {"tray", "tray/"}, {"tray_size", "tray_size/"},
                 {"tray_coarse", coarse_kg > 0.0 ? "tray_coarse/" : ""}, {"matches", "matches.csv"}}}};
  out.update(photo_psd_scores(pt, pi, feed_kg));
  if (!scattered_json.is_null()) out["scattered"] = scattered_json;
  write_json_atomic(opt.out_dir / "validation.json", out);
  std::string md = fmt::format(
      "# Sizing validation of {} ({} tray)\n\n| measure | value |\n|---|---|\n"
      "| velocity (measured, true) | {:.4f} ± {:.4f} m/s, {:.4f} m/s (rel. error {:.2e}, {} frames) |\n"
      "| fragments (true in view, detected, matched IoU >= 0.5) | {}, {}, {} |\n| count recall, precision | {:.3f}, {:.3f} |\n"
      "| median sieve-size rel. error (matched) | {:.3f} |\n| median mass rel. error (matched) | {:.3f} |\n"
      "| psd_agreement (coarse fraction from its photo, sieves below 4.75 mm) | {:.4f} |\n| psd_agreement_image_only | {:.4f} |\n"
      "| photo mass / weighed feed | {:.3f} |\n| psd_agreement_image_relative (classes as shares of the photo's mass) | {:.4f} |\n\n{}\n\n"
      "Overlays: `flight_size/overlay_NNNN.png`, `tray_size/overlay_0000.png`.\n",
      opt.run_dir.string(), opt.layout, v_meas, out["velocity_uncertainty_mps"].get<double>(), v_true, out["velocity_rel_error"].get<double>(),
      out["velocity_frames"].get<size_t>(), in_view, det.particles.size(), tray.matched, out["count_recall"].get<double>(),
      out["count_precision"].get<double>(), out["median_size_rel_error"].get<double>(), out["median_mass_rel_error"].get<double>(),
      out["psd_agreement"].get<double>(), out["psd_agreement_image_only"].get<double>(), out["photo_mass_fraction"].get<double>(),
      out["psd_agreement_image_relative"].get<double>(), out["psd_note"].get<std::string>());
  if (!scattered_json.is_null())
    md += fmt::format(
        "\n## The same fragments poured and settled as a pile (`tray_scattered/`)\n\n| measure | value |\n|---|---|\n"
        "| fragments (true in view, detected, matched IoU >= 0.5 against the visible part) | {}, {}, {} |\n"
        "| fragments touching another at rest | {} |\n| count recall, precision | {:.3f}, {:.3f} |\n"
        "| median sieve-size rel. error (matched) | {:.3f} |\n| psd_agreement_image_only | {:.4f} |\n"
        "| photo mass / weighed feed | {:.3f} |\n| psd_agreement_image_relative | {:.4f} |\n",
        scattered_json["fragments_true"].get<size_t>(), scattered_json["fragments_detected"].get<size_t>(),
        scattered_json["fragments_matched"].get<size_t>(), scattered_json["fragments_touching_another"].get<int>(),
        scattered_json["count_recall"].get<double>(), scattered_json["count_precision"].get<double>(),
        scattered_json["median_size_rel_error"].get<double>(), scattered_json["psd_agreement_image_only"].get<double>(),
        scattered_json["photo_mass_fraction"].get<double>(), scattered_json["psd_agreement_image_relative"].get<double>());
  write_file_atomic(opt.out_dir / "report.md", md);
  return out;
}

SweepGrid load_sweep_grid(const fs::path& file) {
  cv::FileStorage f = imaging::open_file_storage(file, "sweep file", {{"exposure_s", core::StorageKind::Numbers}, {"read_noise_e", core::StorageKind::Numbers},
                                                                      {"resolution_px", core::StorageKind::Numbers}});
  SweepGrid g;
  if (!f["exposure_s"].empty()) f["exposure_s"] >> g.exposure_s;
  if (!f["read_noise_e"].empty()) f["read_noise_e"] >> g.read_noise_e;
  if (!f["resolution_px"].empty()) f["resolution_px"] >> g.resolution_px;
  if (g.exposure_s.empty() || g.read_noise_e.empty() || g.resolution_px.empty())
    throw InputError(file.string(), 0, "exposure_s", "expected non-empty lists exposure_s, read_noise_e, resolution_px");
  for (int r : g.resolution_px)
    if (r < 16) throw InputError(file.string(), 0, "resolution_px", "expected resolutions >= 16 px");
  return g;
}

nlohmann::json sweep_sizing(const ValidateOptions& base, const SweepGrid& grid) {
  fs::create_directories(base.out_dir);
  std::string csv = "exposure_s,read_noise_e,resolution_px,velocity_rel_error,count_recall,count_precision,median_size_rel_error,psd_agreement,psd_agreement_image_only\n";
  nlohmann::json rows = nlohmann::json::array();
  int k = 0;
  for (int r : grid.resolution_px)
    for (double n : grid.read_noise_e)
      for (double e : grid.exposure_s) {
        ValidateOptions o = base;
        o.out_dir = base.out_dir / "cases" / fmt::format("{:03d}", k++);
        o.exposure_s = e;
        o.read_noise_e = n;
        o.resolution_px = r;
        o.replace_outputs = true;  // the sweep owns cases/
        o.score_scattered = false;  // the sweep varies the camera; one layout is enough
        nlohmann::json v;
        try {
          v = validate_sizing(o);
        } catch (const std::exception& ex) {  // one impossible case (say, exposure past the frame interval) does not end the sweep
          const double nan = std::numeric_limits<double>::quiet_NaN();
          v = {{"error", ex.what()}};
          for (const char* key : {"velocity_rel_error", "count_recall", "count_precision", "median_size_rel_error", "psd_agreement",
                                  "psd_agreement_image_only"})
            v[key] = nan;
        }
        csv += fmt::format("{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", e, n, r, v["velocity_rel_error"].get<double>(),
                           v["count_recall"].get<double>(), v["count_precision"].get<double>(), v["median_size_rel_error"].get<double>(),
                           v["psd_agreement"].get<double>(), v["psd_agreement_image_only"].get<double>());
        rows.push_back({{"exposure_s", e}, {"read_noise_e", n}, {"resolution_px", r}, {"case", o.out_dir.filename().string()},
                        {"velocity_rel_error", v["velocity_rel_error"]}, {"count_recall", v["count_recall"]},
                        {"count_precision", v["count_precision"]}, {"median_size_rel_error", v["median_size_rel_error"]},
                        {"psd_agreement", v["psd_agreement"]}, {"psd_agreement_image_only", v["psd_agreement_image_only"]},
                        {"error", v.value("error", "")}});
        fs::remove_all(o.out_dir / "flight");  // keep the measurements, not every rendered frame
      }
  write_file_atomic(base.out_dir / "sweep.csv", csv);
  // The plot: four measures, each against one factor with the other at a fixed value, one line per
  // resolution (data files per line, so gnuplot draws lines through them).
  std::string gp = "set terminal pngcairo size 1400,900\nset output 'sweep.png'\n"
                   "set multiplot layout 2,2 title 'Where video size-detection breaks down (one line per resolution)'\nset grid\nset key bottom right\n";
  const double e0 = grid.exposure_s.front(), n0 = grid.read_noise_e.size() > 1 ? grid.read_noise_e[1] : grid.read_noise_e.front();
  auto panel = [&](const char* x, const char* fixed, double fixed_value, const char* y, const std::string& ylabel, const std::string& xlabel,
                   bool logy) {
    gp += fmt::format("set xlabel '{}'\nset ylabel '{}'\n{}\nplot ", xlabel, ylabel, logy ? "set logscale y" : "unset logscale y");
    for (size_t i = 0; i < grid.resolution_px.size(); ++i) {
      const int r = grid.resolution_px[i];
      std::string data = fmt::format("# {} {}\n", x, y);
      for (const auto& row : rows)
        if (row["resolution_px"] == r && std::abs(row[fixed].get<double>() - fixed_value) < 1e-12 && row[y].is_number())
          data += fmt::format("{} {}\n", row[x].get<double>(), row[y].get<double>());
      const std::string file = fmt::format("sweep_{}_{}_{}px.dat", y, x, r);
      write_file_atomic(base.out_dir / file, data);
      gp += fmt::format("{}'{}' using 1:2 with linespoints lw 2 title '{} px'", i ? ", " : "", file, r);
    }
    gp += "\n";
  };
  panel("exposure_s", "read_noise_e", n0, "velocity_rel_error", "velocity rel. error", fmt::format("flight exposure (s), read noise {:g} e", n0), true);
  panel("read_noise_e", "exposure_s", e0, "count_recall", "count recall (tray)", fmt::format("read noise (e), exposure {:g} s", e0), false);
  panel("read_noise_e", "exposure_s", e0, "median_size_rel_error", "median sieve-size rel. error", fmt::format("read noise (e), exposure {:g} s", e0), false);
  panel("read_noise_e", "exposure_s", e0, "psd_agreement_image_only", "PSD agreement, photo only", fmt::format("read noise (e), exposure {:g} s", e0), false);
  gp += "unset multiplot\n";
  write_file_atomic(base.out_dir / "sweep.gp", gp);
  const bool plotted = core::draw_gnuplot(base.out_dir, "sweep");
  nlohmann::json out = {{"schema", 1}, {"rows", rows}, {"table", "sweep.csv"}, {"plot", plotted ? "sweep.png" : ""}};
  write_json_atomic(base.out_dir / "sweep.json", out);
  return out;
}

}  // namespace crushlab::lab
