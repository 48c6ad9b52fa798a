// End-to-end: the crushlab executable's render, size, calibrate, compare and validate-sizing commands.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_util.hpp"
#include "coco_check.hpp"

using namespace e2e;

TEST(Cli_Render, DefaultFramesMasksTruthSheetAndVideo) {
  const auto run = fresh_dir("render_run");
  ASSERT_EQ(crushlab("run " + asset("scenarios/impact.yaml") + " --out " + run.string() + " --quiet --set time.duration_s=1e-5").code, 0);
  const auto out = fresh_dir("render_out");
  const auto r = crushlab("render " + run.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"camera.yaml", "contact_sheet.png", "impact.avi", "render.json"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  for (int k = 0; k < 4; ++k)
    for (const char* stem : {"frame_", "mask_", "depth_"}) {
      const std::string ext = std::string(stem) == "depth_" ? ".tiff" : ".png";
      EXPECT_TRUE(fs::exists(out / (stem + std::string("000") + std::to_string(k) + ext))) << stem << k;
    }
  const auto j = nlohmann::json::parse(std::ifstream(out / "frame_0003.json"));
  EXPECT_EQ(j["time_after_contact_us"], 295.0);
  ASSERT_GT(j["fragments"].size(), 0u);
  long area = 0;
  for (const auto& f : j["fragments"]) {
    EXPECT_GT(f["projected_area_px"].get<long>(), 0);
    area += f["projected_area_px"].get<long>();
    for (const char* k : {"id", "mass_kg", "volume_m3", "sieve_size_m", "equivalent_diameter_m", "centroid_m", "velocity_m_s"})
      EXPECT_TRUE(f.contains(k)) << k;
  }
  EXPECT_GT(area, 1000);
  EXPECT_GE(check_coco(out), 4u);  // annotations.coco.json: every RLE is its mask's fragment exactly
  // The same run and seed render to the same bytes (noise included).
  const auto again = fresh_dir("render_again");
  ASSERT_EQ(crushlab("render " + run.string() + " --out " + again.string() + " --times 78").code, 0);
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes(again / "mask_0000.png"), bytes(out / "mask_0001.png"));
  const auto twice = fresh_dir("render_twice");
  ASSERT_EQ(crushlab("render " + run.string() + " --out " + twice.string() + " --times 78").code, 0);
  EXPECT_EQ(bytes(again / "frame_0000.png"), bytes(twice / "frame_0000.png"));
  const auto bad = crushlab("render " + run.string() + " --out " + (out / "x").string() + " --camera /nonexistent.yaml");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("/nonexistent.yaml"), std::string::npos) << bad.output;
}

namespace {
// A small impact that breaks (8 mm at 40 m/s), run once per test process (ctest runs tests in
// parallel processes: each gets its own directory).
const fs::path& broken_run() {
  static const fs::path run = [] {
    const auto d = fresh_dir("tray_run_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    const auto r = crushlab("run " + asset("scenarios/impact.yaml") + " --out " + d.string() +
                            " --quiet --set cohesive_particle.diameter_m=0.008");
    EXPECT_EQ(r.code, 0) << r.output;
    return d;
  }();
  return run;
}

size_t fragment_rows(const fs::path& run) {
  std::ifstream in(run / "fragments.csv");
  std::string line;
  size_t n = 0;
  while (std::getline(in, line)) ++n;
  return n - 1;  // header
}
}  // namespace

TEST(Cli_Render, TrayPhotoSettlesEveryFragmentApart) {
  const auto out = fresh_dir("tray_out");
  const auto r = crushlab("render " + broken_run().string() + " --out " + out.string() + " --scene tray --export-meshes obj");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"tray.png", "tray_mask.png", "tray_depth.tiff", "tray.json", "camera.yaml", "render.json", "tray_fragments.obj"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto j = nlohmann::json::parse(std::ifstream(out / "tray.json"));
  const size_t n = fragment_rows(broken_run());
  ASSERT_GT(n, 2u);
  EXPECT_EQ(j["fragments"].size(), n);  // everything collected lies on the tray ...
  EXPECT_EQ(j["fragments_settled"].get<size_t>(), n);
  EXPECT_EQ(check_coco(out), n);
  {  // crushlab score: the truth's own mask scores 1; a results file missing one piece recalls (n - 1) / n
    const std::string coco = (out / "annotations.coco.json").string();
    const auto self = fresh_dir("tray_score_self");
    const auto sr = crushlab("score --truth " + coco + " --masks " + (out / "tray_mask.png").string() + " --out " + self.string());
    ASSERT_EQ(sr.code, 0) << sr.output;
    const auto sj = nlohmann::json::parse(std::ifstream(self / "score.json"));
    EXPECT_DOUBLE_EQ(sj["ap"].get<double>(), 1.0);
    EXPECT_DOUBLE_EQ(sj["count_recall"].get<double>(), 1.0);
    EXPECT_DOUBLE_EQ(sj["psd_agreement"].get<double>(), 1.0);  // the tray's scale from the truth
    nlohmann::json results = nlohmann::json::array();
    const auto cj = nlohmann::json::parse(std::ifstream(coco));
    for (const auto& a : cj["annotations"])
      results.push_back({{"image_id", a["image_id"]}, {"category_id", 1}, {"segmentation", a["segmentation"]}, {"score", 0.5}});
    results.erase(results.begin());
    std::ofstream(self.string() + ".results.json") << results.dump();
    const auto part = fresh_dir("tray_score_part");
    ASSERT_EQ(crushlab("score --truth " + coco + " --results " + self.string() + ".results.json --out " + part.string()).code, 0);
    const auto pj = nlohmann::json::parse(std::ifstream(part / "score.json"));
    EXPECT_NEAR(pj["count_recall"].get<double>(), (static_cast<double>(n) - 1.0) / static_cast<double>(n), 1e-12);
    EXPECT_DOUBLE_EQ(pj["count_precision"].get<double>(), 1.0);
    EXPECT_NEAR(pj["ar"].get<double>(), (static_cast<double>(n) - 1.0) / static_cast<double>(n), 1e-12);
    results[0]["segmentation"] = nlohmann::json::array({nlohmann::json::array({1.0, 2.0, 3.0, 4.0, 5.0, 1.0})});  // a polygon
    std::ofstream(self.string() + ".polygon.json") << results.dump();
    const auto bad = crushlab("score --truth " + coco + " --results " + self.string() + ".polygon.json --out " + fresh_dir("tray_score_bad").string());
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.output.find("key '[0].segmentation': expected an RLE mask"), std::string::npos) << bad.output;
    auto dup = cj;  // two annotations with one id: COCO's evaluation would score them otherwise
    dup["annotations"][1]["id"] = dup["annotations"][0]["id"];
    std::ofstream(self.string() + ".dup.json") << dup.dump();
    const auto twice = crushlab("score --truth " + self.string() + ".dup.json --masks " + (out / "tray_mask.png").string() + " --out " +
                                fresh_dir("tray_score_dup").string());
    EXPECT_EQ(twice.code, 2);
    EXPECT_NE(twice.output.find("key 'annotations[1].id': expected each annotation's id once"), std::string::npos) << twice.output;
  }
  EXPECT_GT(j["mm_per_px_at_tray"].get<double>(), 0.0);
  for (const auto& f : j["fragments"]) {
    EXPECT_GT(f["projected_area_px"].get<long>(), 0) << f["id"];  // ... in view,
    EXPECT_FALSE(f["touching"].get<bool>()) << f["id"];            // apart,
    EXPECT_GE(f["settle"]["contacts"].get<int>(), 3) << f["id"];   // and resting on at least three points
  }
  // --touching lays neighbours against each other; the sieve keeps only the coarse ones.
  const auto touch = fresh_dir("tray_touch");
  ASSERT_EQ(crushlab("render " + broken_run().string() + " --out " + touch.string() + " --scene tray --touching").code, 0);
  const auto t = nlohmann::json::parse(std::ifstream(touch / "tray.json"));
  size_t touching = 0;
  for (const auto& f : t["fragments"]) touching += f["touching"].get<bool>() ? 1 : 0;
  EXPECT_GT(touching, n / 2);
  // --layout scattered pours them: all settle, most in view, some touching others.
  const auto pour = fresh_dir("tray_pour");
  ASSERT_EQ(crushlab("render " + broken_run().string() + " --out " + pour.string() + " --scene tray --layout scattered").code, 0);
  const auto pj = nlohmann::json::parse(std::ifstream(pour / "tray.json"));
  EXPECT_EQ(pj["layout"], "scattered");
  EXPECT_TRUE(pj["pile"]["settled"].get<bool>());
  EXPECT_EQ(pj["fragments"].size(), n);
  check_coco(pour);  // pieces lying on others: each annotation its visible pixels only
  size_t in_view = 0, leaning = 0;
  for (const auto& f : pj["fragments"]) {
    in_view += f["projected_area_px"].get<long>() > 0 ? 1 : 0;
    leaning += f["settle"]["fragments_touching"].get<int>() > 0 ? 1 : 0;
  }
  EXPECT_GT(in_view, 9 * n / 10);
  EXPECT_GT(leaning, 0u);
  EXPECT_NE(crushlab("render " + broken_run().string() + " --out " + pour.string() + " --force --scene tray --layout heap").code, 0);
  const auto sieved = fresh_dir("tray_sieved");
  ASSERT_EQ(crushlab("render " + broken_run().string() + " --out " + sieved.string() + " --scene tray --look dem --min-sieve-mm 1.5").code, 0);
  const auto sv = nlohmann::json::parse(std::ifstream(sieved / "tray.json"));
  EXPECT_LT(sv["fragments"].size(), n);
  for (const auto& f : sv["fragments"]) EXPECT_GE(f["sieve_size_m"].get<double>(), 1.5e-3);
}

TEST(Cli_Render, PhotoFlightExportsMeshesAndRefusesBadOptions) {
  const auto out = fresh_dir("photo_flight");
  const auto r = crushlab("render " + broken_run().string() + " --out " + out.string() + " --look photo --times 0,295 --export-meshes ply");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"frame_0000.png", "frame_0001.png", "mask_0001.png", "fragments_0000.ply", "fragments_0001.ply"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto j = nlohmann::json::parse(std::ifstream(out / "frame_0001.json"));
  EXPECT_EQ(j["look"], "photo");
  EXPECT_GT(j["fragments"].size(), 1u);
  EXPECT_NE(crushlab("render " + broken_run().string() + " --out " + out.string() + " --look cartoon").code, 0);
  EXPECT_NE(crushlab("render " + broken_run().string() + " --out " + out.string() + " --scene moon").code, 0);
  const auto dem = crushlab("render " + broken_run().string() + " --out " + out.string() + " --look dem --export-meshes obj");
  EXPECT_EQ(dem.code, 2);
  EXPECT_NE(dem.output.find("--export-meshes"), std::string::npos) << dem.output;
}

TEST(Cli_Imaging, ValidateSizingMeetsItsTargetsOnABrokenImpact) {
  const auto out = fresh_dir("validate");
  const auto r = crushlab("validate-sizing " + broken_run().string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"validation.json", "report.md", "matches.csv", "flight_size/velocity.json", "flight_size/overlay_0000.png",
                        "tray_size/sizes.csv", "tray_size/psd.csv", "tray_size/overlay_0000.png", "tray/tray.png", "flight/background.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto v = nlohmann::json::parse(std::ifstream(out / "validation.json"));
  std::printf("validation (8 mm, 40 m/s): velocity %.4f vs %.4f m/s (rel. error %.2e), recall %.3f, precision %.3f, median size error %.3f, "
              "psd_agreement %.4f, image only %.4f\n",
              v["velocity_measured_mps"].get<double>(), v["velocity_true_mps"].get<double>(), v["velocity_rel_error"].get<double>(),
              v["count_recall"].get<double>(), v["count_precision"].get<double>(), v["median_size_rel_error"].get<double>(),
              v["psd_agreement"].get<double>(), v["psd_agreement_image_only"].get<double>());
  EXPECT_LE(v["velocity_rel_error"].get<double>(), 0.005);
  EXPECT_GE(v["count_recall"].get<double>(), 0.95);
  EXPECT_GE(v["count_precision"].get<double>(), 0.95);
  // COCO's AP50 counts a detection at IoU 0.5 as the count recall does, with the ranking on top.
  EXPECT_GE(v["coco"]["ap50"].get<double>(), 0.9);
  EXPECT_LE(v["coco"]["ap"].get<double>(), v["coco"]["ap50"].get<double>());
  EXPECT_LE(v["median_size_rel_error"].get<double>(), 0.15);
  EXPECT_GE(v["psd_agreement"].get<double>(), 0.95);
  EXPECT_GT(v["psd_agreement_image_only"].get<double>(), 0.5);
  // The diagnostics of the photo-only PSD, from the PSD block: its estimated mass as a share of the
  // feed (the undetected class is the rest), and its classes as shares of that mass against the truth.
  const auto& psd = v["psd"];
  const double undetected = psd["image_undetected"].get<double>(), mass_fraction = v["photo_mass_fraction"].get<double>();
  EXPECT_GT(mass_fraction, 0.0);
  if (mass_fraction <= 1.0) {
    EXPECT_NEAR(mass_fraction, 1.0 - undetected, 1e-9);
  }
  double d = 0.0;
  for (size_t k = 0; k < psd["truth"].size(); ++k)
    d += std::abs(psd["image"][k].get<double>() / (1.0 - undetected) - psd["truth"][k].get<double>());
  EXPECT_NEAR(v["psd_agreement_image_relative"].get<double>(), 1.0 - 0.5 * d, 1e-9);
  const auto vel = nlohmann::json::parse(std::ifstream(out / "flight_size" / "velocity.json"));
  EXPECT_TRUE(vel.contains("velocity_mps") && vel.contains("uncertainty_mps"));
  // The second layout, poured: scored on the visible parts.
  ASSERT_TRUE(v.contains("scattered"));
  const auto& sc = v["scattered"];
  std::printf("scattered tray: recall %.3f, precision %.3f, median size error %.3f (%d of %d fragments touching another)\n",
              sc["count_recall"].get<double>(), sc["count_precision"].get<double>(), sc["median_size_rel_error"].get<double>(),
              sc["fragments_touching_another"].get<int>(), sc["fragments_true"].get<int>());
  EXPECT_GE(sc["count_recall"].get<double>(), 0.5);
  EXPECT_GE(sc["count_precision"].get<double>(), 0.5);
  EXPECT_TRUE(fs::exists(out / "matches_scattered.csv"));
  EXPECT_TRUE(fs::exists(out / "tray_scattered_size" / "overlay_0000.png"));
}

TEST(Cli_Imaging, SweepCalibrateSizeAndCompare) {
  // A two-case sweep at 256 px.
  const auto grid = fs::temp_directory_path() / "crushlab_e2e_grid.yaml";
  { std::ofstream(grid) << "%YAML:1.0\n---\nexposure_s: [ 1.0e-5 ]\nread_noise_e: [ 0.0, 100.0 ]\nresolution_px: [ 256 ]\n"; }
  const auto sw = fresh_dir("sweep");
  const auto r = crushlab("validate-sizing " + broken_run().string() + " --out " + sw.string() + " --sweep --sweep-file " + grid.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(sw / "sweep.png"));
  std::ifstream csv(sw / "sweep.csv");
  std::string line;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 3);  // header + 2 cases
  // Calibration from OpenCV's sample chessboards, through the CLI.
  std::string boards;
  for (int i = 1; i <= 14; ++i) {
    const std::string f = "/usr/share/doc/opencv-doc/examples/data/left" + std::string(i < 10 ? "0" : "") + std::to_string(i) + ".jpg";
    if (fs::exists(f)) boards += " " + f;
  }
  const auto cam = fresh_dir("calib") / "camera.yaml";
  fs::create_directories(cam.parent_path());
  const auto c = crushlab("calibrate" + boards + " --board 9x6 --square 25 --out " + cam.string());
  ASSERT_EQ(c.code, 0) << c.output;
  EXPECT_NE(c.output.find("RMS reprojection error 0."), std::string::npos) << c.output;
  EXPECT_TRUE(fs::exists(cam));
  // Sizing a real photo with a scale bar, and comparing it with a rendered tray.
  const auto coins = fresh_dir("coins");
  const std::string coins_png = "/usr/lib/python3/dist-packages/skimage/data/coins.png";
  const auto s = crushlab("size " + coins_png + " --scale-mm-per-px 0.1 --sizing " + asset("imaging/coins.yaml") + " --out " + coins.string());
  ASSERT_EQ(s.code, 0) << s.output;
  EXPECT_NE(s.output.find("24 fragments"), std::string::npos) << s.output;
  const auto cmp = fresh_dir("compare");
  const auto tray = sw / "cases" / "000" / "tray";
  const auto k = crushlab("compare --render " + (tray / "tray.png").string() + " --render-background " + (tray / "background.png").string() +
                          " --render-calib " + (tray / "camera.yaml").string() + " --photo " + coins_png + " --photo-scale-mm-per-px 0.1 --out " +
                          cmp.string());
  ASSERT_EQ(k.code, 0) << k.output;
  EXPECT_TRUE(fs::exists(cmp / "compare.png"));
  const auto j = nlohmann::json::parse(std::ifstream(cmp / "compare.json"));
  EXPECT_TRUE(j["ks_distance"].contains("circularity"));
  // Bad input: a missing folder is refused with its name.
  const auto bad = crushlab("size /nonexistent/frames --scale-mm-per-px 0.1 --out " + (cmp / "x").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("/nonexistent/frames"), std::string::npos) << bad.output;
}
