// imaging/ against closed form (synthetic shapes, projection), and against real photos: OpenCV's
// sample chessboards (Debian opencv-doc) and scikit-image's coins.png (Debian python3-skimage).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <filesystem>
#include <map>
#include <numbers>
#include <sstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "crushlab/imaging.hpp"
#include "crushlab/core/error.hpp"

using namespace crushlab;
using namespace crushlab::imaging;
namespace fs = std::filesystem;

namespace {

const fs::path kChessboards = "/usr/share/doc/opencv-doc/examples/data";
const fs::path kCoins = "/usr/lib/python3/dist-packages/skimage/data/coins.png";

SizingParams plain() {
  SizingParams p;
  p.open_radius_px = 0;
  p.split_touching = false;
  return p;
}

TEST(Imaging_Sizing, EllipseAndRectangleDescriptorsMatchClosedForm) {
  // An ellipse with axes 120 x 60 px and a 100 x 30 px rectangle, at 0.05 mm per pixel.
  // The ellipse digitised exactly: a pixel is in when its centre is.
  cv::Mat img = cv::Mat::zeros(400, 600, CV_8UC1);
  const double ca = std::cos(-30.0 * std::numbers::pi / 180.0), sa = std::sin(-30.0 * std::numbers::pi / 180.0);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < 300; ++x) {
      const double u = (x - 150) * ca + (y - 200) * sa, v = -(x - 150) * sa + (y - 200) * ca;
      if (u * u / 3600.0 + v * v / 900.0 <= 1.0) img.at<unsigned char>(y, x) = 200;
    }
  cv::rectangle(img, cv::Rect(380, 150, 100, 30), cv::Scalar(200), cv::FILLED);
  const double s = 0.05;
  const SizingResult r = size_particles(img, {}, PlaneScale::uniform(s), plain());
  ASSERT_EQ(r.particles.size(), 2u);
  const Particle& e = r.particles[0].centroid_px.x < 300 ? r.particles[0] : r.particles[1];
  const Particle& q = &e == &r.particles[0] ? r.particles[1] : r.particles[0];
  EXPECT_NEAR(e.area_mm2 / (std::numbers::pi * 60 * 30 * s * s), 1.0, 0.01);
  EXPECT_NEAR(e.feret_max_mm, 120 * s, 1.5 * s);
  EXPECT_NEAR(e.feret_min_mm, 60 * s, 1.5 * s);
  EXPECT_NEAR(e.major_mm / (120 * s), 1.0, 0.02);
  EXPECT_NEAR(e.minor_mm / (60 * s), 1.0, 0.02);
  EXPECT_NEAR(e.ellipse_angle_deg, 30.0, 1.0);  // counter-clockwise as seen (image y down), as ImageJ
  EXPECT_GT(e.solidity, 0.97);
  EXPECT_NEAR(e.centroid_px.x, 150.0, 0.05);
  EXPECT_NEAR(e.centroid_px.y, 200.0, 0.05);
  // The rectangle: Feret min its short side, max its diagonal, area exact.
  EXPECT_NEAR(q.area_mm2, 100 * 30 * s * s, 1e-9);
  EXPECT_NEAR(q.feret_min_mm, 30 * s, 1e-9);
  EXPECT_NEAR(q.feret_max_mm, std::hypot(100, 30) * s, 1e-9);
  EXPECT_NEAR(q.solidity, 1.0, 1e-9);
  // The shape model: sieve sqrt((b^2 + c^2) / 2) with c = 0.7 b, ellipsoid volume 2/3 A c.
  const double b = q.feret_min_mm, c = 0.7 * b;
  EXPECT_NEAR(q.sieve_mm, std::sqrt(0.5 * (b * b + c * c)), 1e-12);
  EXPECT_NEAR(q.mass_kg, 2650.0 * 2.0 / 3.0 * q.area_mm2 * c * 1e-9, 1e-15);
}

TEST(Imaging_Sizing, WatershedSplitsTouchingDiscsOnly) {
  cv::Mat img = cv::Mat::zeros(200, 300, CV_8UC1);
  cv::circle(img, cv::Point(100, 100), 40, cv::Scalar(255), cv::FILLED);
  cv::circle(img, cv::Point(175, 100), 40, cv::Scalar(255), cv::FILLED);  // overlapping by 5 px
  cv::ellipse(img, cv::Point(150, 170), cv::Size(60, 15), 0, 0, 360, cv::Scalar(255), cv::FILLED);  // elongated, one body
  SizingParams p = plain();
  EXPECT_EQ(size_particles(img, {}, PlaneScale::uniform(0.1), p).particles.size(), 2u);  // discs merged + ellipse
  p.split_touching = true;
  const SizingResult r = size_particles(img, {}, PlaneScale::uniform(0.1), p);
  ASSERT_EQ(r.particles.size(), 3u);
  for (const auto& q : r.particles) {
    if (q.centroid_px.y < 150) {
      EXPECT_NEAR(q.ecd_mm, 8.0, 0.3);  // each disc near its own 80 px diameter (less half the lens)
    }
  }
}

TEST(Imaging_Sizing, HMaximaMarkersSplitASmallFragmentOffALargeOne) {
  // A 12 px disc touching a 40 px one: the share-of-peak markers (0.4 x 40 = 16 px) miss the small
  // disc; h-maxima markers (dynamic 2 px) find both. (Merging then keeps them apart only with
  // split_merge_ratio above 0.67: the neck of this 3 px overlap is that wide against the small disc.)
  cv::Mat img = cv::Mat::zeros(200, 260, CV_8UC1);
  cv::circle(img, cv::Point(90, 100), 40, cv::Scalar(255), cv::FILLED);
  cv::circle(img, cv::Point(90 + 40 + 12 - 3, 100), 12, cv::Scalar(255), cv::FILLED);
  SizingParams p = plain();
  p.split_touching = true;
  p.split_method = "level";
  EXPECT_EQ(size_particles(img, {}, PlaneScale::uniform(0.1), p).particles.size(), 1u);
  p.split_method = "dynamic";
  p.split_dynamic_px = 2.0;
  const SizingResult r = size_particles(img, {}, PlaneScale::uniform(0.1), p);
  ASSERT_EQ(r.particles.size(), 2u);
  const double small = std::min(r.particles[0].ecd_mm, r.particles[1].ecd_mm);
  EXPECT_NEAR(small, 2.4, 0.3);  // 24 px across, less what the watershed line gives the large disc
}

TEST(Imaging_Sizing, BackgroundSubtractionAndPsdWithUndetectedMass) {
  cv::Mat bg(300, 300, CV_8UC1, cv::Scalar(90));
  cv::Mat img = bg.clone();
  cv::circle(img, cv::Point(80, 80), 30, cv::Scalar(160), cv::FILLED);
  cv::circle(img, cv::Point(200, 200), 12, cv::Scalar(30), cv::FILLED);  // darker than the background: still found
  const SizingResult r = size_particles(img, bg, PlaneScale::uniform(0.2), plain());
  ASSERT_EQ(r.particles.size(), 2u);
  double detected = 0.0;
  for (const auto& q : r.particles) detected += q.mass_kg;
  const Psd psd = particle_psd(r.particles, {}, 2.0 * detected);
  EXPECT_NEAR(psd.detected_kg, detected, 1e-15);
  EXPECT_NEAR(psd.undetected_kg, detected, 1e-15);  // what the image misses is reported, not dropped
  double sum = 0.0;
  for (double w : psd.retained_fraction) sum += w;
  EXPECT_NEAR(sum, 0.5, 1e-12);
  // Class: a 12 mm disc (Feret min 61 px x 0.2 mm) retained on 9.5 mm, a 4.8 mm one on 2.36 mm.
  const auto cls = [&](double sieve) {
    size_t k = 0;
    while (k + 1 < psd.sieve_mm.size() && psd.sieve_mm[k] >= sieve) ++k;
    return psd.sieve_mm[k];
  };
  for (const auto& q : r.particles) EXPECT_GT(psd.retained_kg[std::find(psd.sieve_mm.begin(), psd.sieve_mm.end(), cls(q.sieve_mm)) - psd.sieve_mm.begin()], 0.0);
  EXPECT_DOUBLE_EQ(psd_agreement(psd.retained_fraction, psd.retained_fraction), 1.0);
  EXPECT_DOUBLE_EQ(ks_distance({1, 2, 3}, {1, 2, 3}), 0.0);
  EXPECT_DOUBLE_EQ(ks_distance({1, 2}, {3, 4}), 1.0);
}

TEST(Imaging_Camera, PlaneScaleInvertsTheProjectionWithDistortion) {
  CameraModel cam;
  cam.size = {1024, 768};
  cam.K = cv::Matx33d(1200, 0, 511.5, 0, 1210, 383.5, 0, 0, 1);
  cam.distortion = (cv::Mat_<double>(1, 5) << -0.2, 0.05, 0.001, -0.002, 0.0);
  cv::Vec3d rv(2.6, 0.1, 0.05);  // looking down at the plane z = 0 from about 0.5 m
  cv::Mat r;
  cv::Rodrigues(rv, r);
  cam.R = cv::Matx33d(r);
  cam.t = cv::Vec3d(0.01, -0.02, 0.5);
  cam.has_pose = true;
  const PlaneScale ps = PlaneScale::on_plane(cam, {0, 0, 0}, {0, 0, 1});
  const std::vector<cv::Point3d> world{{0.0, 0.0, 0.0}, {0.05, 0.02, 0.0}, {-0.04, 0.06, 0.0}, {0.08, -0.05, 0.0}};
  std::vector<cv::Point2d> px;
  cv::projectPoints(world, rv, cam.t, cv::Mat(cam.K), cam.distortion, px);
  // Distances between plane points come back through pixels to within a micrometre.
  for (size_t i = 1; i < world.size(); ++i) {
    const double truth = cv::norm(world[i] - world[0]);
    EXPECT_NEAR(cv::norm(ps.to_plane_m(px[i]) - ps.to_plane_m(px[0])), truth, 1e-6) << i;
  }
  const auto file = fs::temp_directory_path() / "crushlab_camera_model.yaml";
  cam.save(file);
  const CameraModel back = CameraModel::load(file);
  EXPECT_TRUE(back.has_pose);
  EXPECT_NEAR(cv::norm(cv::Mat(back.K), cv::Mat(cam.K)), 0.0, 1e-9);
  EXPECT_NEAR(cv::norm(back.distortion, cam.distortion), 0.0, 1e-12);
  EXPECT_THROW(CameraModel::load("/nonexistent/camera.yaml"), InputError);
  EXPECT_THROW(PlaneScale::uniform(0.0), InputError);
}

TEST(Imaging_Velocity, DiscTrackGivesItsSpeedAndStopsAtContact) {
  // A disc moving 40.3 px per frame at 10,000 frames/s, 0.05 mm per pixel (20.15 m/s), with noise;
  // from frame 6 it sticks (contact): the fit must use frames 0-5 only.
  cv::RNG rng(3);
  const cv::Mat bg(600, 300, CV_8UC1, cv::Scalar(20));
  std::vector<cv::Mat> frames;
  std::vector<double> t;
  for (int k = 0; k < 9; ++k) {
    cv::Mat f(600, 300, CV_32F, cv::Scalar(20));
    const double y = 60.0 + 40.3 * std::min(k, 6) + (k > 6 ? 0.0 : 0.0);
    // Anti-aliased disc by supersampling, so the centroid moves sub-pixel.
    cv::Mat big = cv::Mat::zeros(600 * 4, 300 * 4, CV_32F);
    cv::circle(big, cv::Point2d(150.0 * 4 + 1.5, y * 4 + 1.5), 25 * 4, cv::Scalar(180), cv::FILLED, cv::LINE_8);
    cv::Mat small;
    cv::resize(big, small, f.size(), 0, 0, cv::INTER_AREA);
    f += small;
    cv::Mat noise(f.size(), CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
    f += noise;
    cv::Mat f8;
    f.convertTo(f8, CV_8U);
    frames.push_back(f8);
    t.push_back(k * 1e-4);
  }
  VelocityParams vp;
  vp.gate_a_px = 100.0;  // light gates at rows 100 and 250: crossed between frames 0-1 and 3-4
  vp.gate_b_px = 250.0;
  const VelocityResult v = measure_velocity(frames, t, bg, PlaneScale::uniform(0.05), vp);
  ASSERT_TRUE(v.measured) << v.reason;
  EXPECT_EQ(v.track.size(), 7u);  // frames 0-6: frame 7 leaves the constant-velocity track
  EXPECT_NEAR(v.velocity_mps, 40.3 * 0.05e-3 / 1e-4, 0.005 * 20.15);
  EXPECT_NEAR(v.two_point_mps, 20.15, 0.01 * 20.15);
  ASSERT_TRUE(v.gates_measured);
  EXPECT_NEAR(v.gate_mps, 20.15, 0.01 * 20.15);
  EXPECT_NEAR(v.gate_t_b_s - v.gate_t_a_s, 150.0 / 40.3 * 1e-4, 2e-6);  // 150 px at 40.3 px per frame
  EXPECT_GT(v.uncertainty_mps, 0.0);
  EXPECT_LT(std::abs(v.velocity_mps - 20.15), 5.0 * v.uncertainty_mps + 1e-3);  // the stated uncertainty covers the error
}

TEST(Imaging_Calibration, OpenCvSampleChessboardsCalibrateBelowHalfAPixel) {
  std::vector<fs::path> files;
  for (int i = 1; i <= 14; ++i) {
    const auto f = kChessboards / cv::format("left%02d.jpg", i);
    if (fs::exists(f)) files.push_back(f);
  }
  ASSERT_GE(files.size(), 12u) << "OpenCV's sample images are missing: run scripts/deps.sh (Debian opencv-doc)";
  const CalibrationResult r = calibrate_chessboard(files, {9, 6}, 0.025);
  std::printf("chessboard calibration: %zu of %zu images, RMS %.4f px, fx %.2f, fy %.2f, cx %.2f, cy %.2f\n", r.used.size(),
              files.size(), r.rms_px, r.camera.K(0, 0), r.camera.K(1, 1), r.camera.K(0, 2), r.camera.K(1, 2));
  EXPECT_LT(r.rms_px, 0.5);
  EXPECT_GE(r.used.size(), 12u);
  EXPECT_NEAR(r.camera.K(0, 0), r.camera.K(1, 1), 0.02 * r.camera.K(0, 0));  // square pixels
  EXPECT_NEAR(r.camera.K(0, 2), 0.5 * r.camera.size.width, 0.1 * r.camera.size.width);
  EXPECT_THROW(calibrate_chessboard({files[0]}, {9, 6}, 0.025), std::runtime_error);  // one view is not enough
}

TEST(Imaging_Coins, FindsTheTwentyFourCoinsAndTheirSizes) {
  ASSERT_TRUE(fs::exists(kCoins)) << "scikit-image's coins.png is missing: run scripts/deps.sh (Debian python3-skimage)";
  const SizingParams p = load_sizing_params(std::string(CRUSHLAB_ASSETS_DIR) + "/imaging/coins.yaml");
  const SizingResult r = size_particles(cv::imread(kCoins.string(), cv::IMREAD_UNCHANGED), {}, PlaneScale::uniform(0.1), p);
  ASSERT_EQ(r.particles.size(), 24u);
  // Coins are round: the area's diameter agrees with the mean Feret diameter for nearly all of them.
  int round = 0;
  std::vector<std::pair<double, cv::Point2d>> by_size;
  double row2 = 0.0, row4 = 0.0;
  int n2 = 0, n4 = 0;
  for (const auto& q : r.particles) {
    if (std::abs(0.5 * (q.feret_max_mm + q.feret_min_mm) / q.ecd_mm - 1.0) < 0.05) ++round;
    by_size.push_back({q.ecd_mm, q.centroid_px});
    if (q.centroid_px.y > 100 && q.centroid_px.y < 150) { row2 += q.ecd_mm; ++n2; }
    if (q.centroid_px.y > 240) { row4 += q.ecd_mm; ++n4; }
  }
  EXPECT_GE(round, 20);
  // The sizes follow the coin types: the two large coins at the right ends of rows 1 and 3 are the
  // largest found, and the bottom row's coins are larger than the second row's.
  std::sort(by_size.begin(), by_size.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (int k = 0; k < 2; ++k) EXPECT_GT(by_size[k].second.x, 320.0) << k;
  ASSERT_EQ(n2, 6);
  ASSERT_EQ(n4, 6);
  EXPECT_GT(row4 / n4, 1.1 * row2 / n2);
}

// The defaults (assets/imaging/sizing.yaml, what `crushlab size` uses with no --sizing) on real photos:
// OpenCV's smarties.png holds 14 candies and two shadow specks (49 and 72 px beside ~2,200): the
// speck rule drops them; detect_blob.png's shapes (572 px and up) all stay. Without the rule, 16.
TEST(Imaging_Sizing, DefaultsDropSpecksBesideTheObjects) {
  const SizingParams p = load_sizing_params(std::string(CRUSHLAB_ASSETS_DIR) + "/imaging/sizing.yaml");
  const fs::path data = "/usr/share/doc/opencv-doc/examples/data";
  const cv::Mat smarties = cv::imread((data / "smarties.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(smarties.empty());
  EXPECT_NEAR(static_cast<double>(size_particles(smarties, {}, PlaneScale::uniform(0.1), p).particles.size()), 14.0, 1.0);
  SizingParams off = p;
  off.speck_area_rel = 0.0;
  EXPECT_EQ(size_particles(smarties, {}, PlaneScale::uniform(0.1), off).particles.size(), 16u);
  const cv::Mat blobs = cv::imread((data / "detect_blob.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(size_particles(blobs, {}, PlaneScale::uniform(0.1), p).particles.size(), size_particles(blobs, {}, PlaneScale::uniform(0.1), off).particles.size());
}

TEST(Imaging_Sizing, ResultsDoNotDependOnTheThreadCount) {
  cv::Mat img = cv::Mat::zeros(512, 512, CV_8UC1);
  cv::RNG rng(11);
  for (int k = 0; k < 120; ++k)  // discs of many sizes, some touching
    cv::circle(img, cv::Point(rng.uniform(10, 502), rng.uniform(10, 502)), rng.uniform(3, 25), cv::Scalar(200), cv::FILLED);
  SizingParams p;
  cv::setNumThreads(1);
  const SizingResult a = size_particles(img, {}, PlaneScale::uniform(0.1), p);
  cv::setNumThreads(2);
  const SizingResult b = size_particles(img, {}, PlaneScale::uniform(0.1), p);
  cv::setNumThreads(-1);
  ASSERT_EQ(a.particles.size(), b.particles.size());
  ASSERT_GT(a.particles.size(), 40u);
  for (size_t i = 0; i < a.particles.size(); ++i) {
    EXPECT_EQ(a.particles[i].area_px, b.particles[i].area_px);
    EXPECT_EQ(a.particles[i].feret_min_mm, b.particles[i].feret_min_mm);
  }
  EXPECT_EQ(cv::countNonZero(a.labels != b.labels), 0);
}

TEST(Imaging_Sizing, BadSizingFileIsRefused) {
  const auto f = fs::temp_directory_path() / "crushlab_bad_sizing.yaml";
  { std::ofstream(f) << "%YAML:1.0\n---\nthreshold: magic\n"; }
  try {
    load_sizing_params(f);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "threshold");
  }
  EXPECT_THROW(load_sizing_params("/nonexistent/sizing.yaml"), InputError);
}

}  // namespace

TEST(Imaging_Settings, MisspeltSizingKeyIsRefusedWithItsLine) {
  const auto f = std::filesystem::temp_directory_path() / ("crushlab_sizing_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(f) << "%YAML:1.0\n---\nthreshold: otsu\ndark_object: 1\n";
  try {
    load_sizing_params(f);
    FAIL() << "a misspelt sizing key was ignored";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "dark_object");
    EXPECT_EQ(e.line(), 4);
    EXPECT_NE(e.expected().find("dark_objects"), std::string::npos) << e.what();
  }
  std::filesystem::remove(f);
  EXPECT_NO_THROW(load_sizing_params(std::string(CRUSHLAB_ASSETS_DIR) + "/imaging/sizing.yaml"));
}

TEST(Imaging_LabChain, WeighedCoarseMassIsSplitAsThePhotoShowsIt) {
  // Two fragments on the photo, 10 g at 11 mm and 30 g at 5.5 mm; the coarse fraction weighed 50 g.
  std::vector<Particle> photo(2);
  photo[0].sieve_mm = 11.0;
  photo[0].mass_kg = 0.010;
  photo[1].sieve_mm = 5.5;
  photo[1].mass_kg = 0.030;
  const std::vector<double> apertures{13.2, 9.5, 4.75, 2.36};
  const std::vector<double> kg = split_weighed_mass(photo, apertures, 0.050);
  ASSERT_EQ(kg.size(), apertures.size() + 1);  // the pan
  EXPECT_DOUBLE_EQ(kg[0], 0.0);
  EXPECT_DOUBLE_EQ(kg[1], 0.050 * 0.25);  // retained on the first sieve it does not pass: 9.5 mm
  EXPECT_DOUBLE_EQ(kg[2], 0.050 * 0.75);
  // A fragment the photo measures below the lab sieve was retained on it: it counts in the 4.75 mm class.
  photo[1].sieve_mm = 4.2;
  const std::vector<double> low = split_weighed_mass(photo, apertures, 0.050);
  EXPECT_DOUBLE_EQ(low[2], 0.050 * 0.75);
  EXPECT_DOUBLE_EQ(low[3], 0.0);
  // Nothing on the photo: nothing to split.
  for (double w : split_weighed_mass({}, apertures, 0.050)) EXPECT_EQ(w, 0.0);
}

// ImageJ 1.53t's Analyze Particles on five shapes (tests/imaging/imagej/: the shapes, ImageJ's Results
// tables and the macro that made them): the columns of the same name within 0.5 % (angles 0.5 deg).
namespace {
const fs::path kImageJ = fs::path(CRUSHLAB_TESTS_DIR) / "imaging/imagej";
SizingParams imagej_params() {  // the binary images as ImageJ's macro thresholds them (128-255), every particle kept
  SizingParams p = plain();
  p.threshold = "fixed";
  p.fixed_threshold = 128;
  p.min_area_px = 1;
  return p;
}
}  // namespace

TEST(Imaging_ImageJ, ResultsMatchAnalyzeParticles) {
  const fs::path& dir = kImageJ;
  const SizingParams p = imagej_params();
  for (const char* name : {"disk", "square", "ellipse", "lshape", "diagonal"}) {
    const cv::Mat img = cv::imread((dir / (std::string(name) + ".pgm")).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(img.empty()) << name;
    const SizingResult r = size_particles(img, {}, PlaneScale::uniform(1.0), p);
    ASSERT_EQ(r.particles.size(), 1u) << name << ": ImageJ finds one (8-connected) particle";
    const Particle& q = r.particles[0];
    std::ifstream in(dir / (std::string(name) + ".csv"));
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    std::map<std::string, double> ij;
    std::stringstream hs(header), rs(row);
    for (std::string h, v; std::getline(hs, h, ',') && std::getline(rs, v, ',');) ij[h] = std::atof(v.c_str());
    const std::vector<std::pair<const char*, double>> ours{{"Area", q.area_mm2},       {"Perim.", q.perimeter_mm}, {"Major", q.major_mm},
                                                          {"Minor", q.minor_mm},      {"Circ.", q.circularity},   {"Feret", q.feret_max_mm},
                                                          {"MinFeret", q.feret_min_mm}, {"AR", q.aspect_ratio},  {"Round", q.roundness},
                                                          {"Solidity", q.solidity}};
    for (const auto& [col, v] : ours) {
      std::printf("[imagej] %-8s %-9s crushlab %12.6f  ImageJ %12.6f  (%+.2e)\n", name, col, v, ij.at(col), v / ij.at(col) - 1);
      EXPECT_NEAR(v, ij.at(col), 0.005 * ij.at(col)) << name << " " << col;
    }
    if (std::abs(ij.at("AR") - 1.0) > 0.01) {  // an ellipse's angle exists only when it is not a circle
      EXPECT_NEAR(q.ellipse_angle_deg, ij.at("Angle"), 0.5) << name;
    }
    if (std::string(name) != "square" && std::string(name) != "disk") {  // diameters that tie: any of their angles is right
      EXPECT_NEAR(q.feret_angle_deg, ij.at("FeretAngle"), 0.5) << name;
    }
  }
}

// Per particle, on many irregular outlines: the fragments of a rendered tray (rows.png: 194 apart;
// pour.png: the poured tray, touching pieces merged into 57 blobs), binarised, measured by ImageJ
// 1.53t itself (README.md beside them). Perim. depends on where ImageJ's traced polygon starts (its
// corner count does), so it and Circ. must agree on every particle, not on average.
TEST(Imaging_ImageJ, EveryParticleMatchesOnTrayFragments) {
  const fs::path& dir = kImageJ;
  SizingParams p = imagej_params();
  p.fill_holes = "none";
  for (const char* name : {"rows", "pour"}) {
    const cv::Mat img = cv::imread((dir / (std::string(name) + ".png")).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(img.empty()) << name;
    const SizingResult r = size_particles(img, {}, PlaneScale::uniform(1.0), p);
    std::ifstream in(dir / (std::string(name) + ".csv"));
    std::string row;
    std::getline(in, row);  // header: ,Area,Perim.,Major,Minor,Angle,Circ.,Feret,FeretX,FeretY,FeretAngle,MinFeret,AR,Round,Solidity
    std::vector<std::vector<double>> ij;
    while (std::getline(in, row)) {
      std::vector<double> v;
      std::stringstream rs(row);
      for (std::string c; std::getline(rs, c, ',');) v.push_back(std::atof(c.c_str()));
      ij.push_back(v);
    }
    ASSERT_EQ(r.particles.size(), ij.size()) << name;  // both number particles in raster order of their first pixel
    int perim_off = 0;
    for (size_t k = 0; k < ij.size(); ++k) {
      const Particle& q = r.particles[k];
      EXPECT_EQ(q.area_px, ij[k][1]) << name << " particle " << k + 1;
      perim_off += std::abs(q.perimeter_mm - ij[k][2]) > 1e-6 ? 1 : 0;
      EXPECT_NEAR(q.perimeter_mm, ij[k][2], 1e-6) << name << " particle " << k + 1;
      EXPECT_NEAR(q.circularity, ij[k][6], 1e-6) << name << " particle " << k + 1;
      EXPECT_NEAR(q.feret_max_mm, ij[k][7], 1e-6 * ij[k][7]) << name << " particle " << k + 1;
      EXPECT_NEAR(q.feret_min_mm, ij[k][11], 1e-3 * ij[k][11]) << name << " particle " << k + 1;
      EXPECT_NEAR(q.major_mm, ij[k][3], 1e-6 * ij[k][3]) << name << " particle " << k + 1;
      EXPECT_NEAR(q.solidity, ij[k][14], 1e-6) << name << " particle " << k + 1;
    }
    std::printf("[imagej] %s: %zu particles, Perim. off on %d\n", name, ij.size(), perim_off);
  }
}

// Polarity without settings on real photos (scikit-image's data, Debian python3-skimage): the coins and
// the Hubble deep field are bright on dark, the horse silhouette dark on white, the gravel (stones filling
// the border) bright on shadowed gaps. Forcing the wrong polarity on the horse takes its white
// background for one object: the warning says so.
TEST(Imaging_Polarity, AutoIsRightOnRealPhotosAndTheWrongOneIsFlagged) {
  const fs::path data = kCoins.parent_path();
  SizingParams p;  // defaults: polarity auto, Otsu
  p.min_area_px = 50;
  for (const auto& [file, dark] : std::vector<std::pair<std::string, bool>>{{"coins.png", false}, {"hubble_deep_field.jpg", false}, {"horse.png", true}, {"gravel.png", false}}) {
    const cv::Mat img = cv::imread((data / file).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(img.empty()) << file;
    const SizingResult r = size_particles(img, {}, PlaneScale::uniform(0.1), p);
    std::printf("[polarity] %-22s %s; %zu objects%s%s\n", file.c_str(), r.polarity.c_str(), r.particles.size(), r.warning.empty() ? "" : "; ",
                r.warning.c_str());
    EXPECT_EQ(r.polarity.rfind(dark ? "dark objects" : "bright objects", 0), 0u) << file << ": " << r.polarity;
    if (file == "gravel.png")  // the guess is said
      EXPECT_NE(r.warning.find("fill the image border"), std::string::npos) << r.warning;
    else
      EXPECT_TRUE(r.warning.empty()) << file << ": " << r.warning;
    EXPECT_GE(r.particles.size(), 1u) << file;
  }
  SizingParams wrong = p;
  wrong.polarity = "bright";
  const SizingResult w = size_particles(cv::imread((data / "horse.png").string(), cv::IMREAD_GRAYSCALE), {}, PlaneScale::uniform(0.1), wrong);
  std::printf("[polarity] horse.png forced bright: %s\n", w.warning.c_str());
  EXPECT_NE(w.warning.find("set polarity: dark in a sizing file"), std::string::npos) << "the white background taken for an object: " << w.warning;
  // Photos where auto guesses wrong (OpenCV's stuff.jpg: objects on a wooden table; scikit-image's
  // microaneurysms.png: dark vessels and spots on bright tissue): the warning names the key and the value to set.
  for (const fs::path& f : {fs::path("/usr/share/doc/opencv-doc/examples/data/stuff.jpg"), data / "microaneurysms.png"}) {
    const SizingResult r = size_particles(cv::imread(f.string(), cv::IMREAD_GRAYSCALE), {}, PlaneScale::uniform(0.1), p);
    std::printf("[polarity] %s: %s; %s\n", f.filename().c_str(), r.polarity.c_str(), r.warning.c_str());
    EXPECT_NE(r.warning.find("polarity: dark"), std::string::npos) << f << ": " << r.warning;
  }
  // Dark discs on white covering 30 % of the border: the lit-pile guess (bright objects) is wrong
  // here, and said so.
  cv::Mat half(200, 200, CV_8UC1, cv::Scalar(230));
  for (int k = 0; k < 2; ++k) {
    const int at = 15 + 100 * k;
    for (const cv::Point c : {cv::Point(at, 0), cv::Point(at, 199), cv::Point(0, at + 50), cv::Point(199, at + 50)})
      cv::circle(half, c, 15, cv::Scalar(30), cv::FILLED);
  }
  const SizingResult h = size_particles(half, {}, PlaneScale::uniform(0.1), p);
  std::printf("[polarity] dark discs on the border: %s; %s\n", h.polarity.c_str(), h.warning.c_str());
  EXPECT_NE(h.warning.find("fill the image border"), std::string::npos) << h.polarity;
}
