// The fuzzing suite (label fuzz): seeded mutations of every input kind (fuzz_mutate.hpp) fed to the
// reader that reads it. Each mutated input must be read or refused with one crushlab::InputError —
// one line naming the mutated file (or a file it names) — and never anything else (another
// exception, a crash under the sanitizers); a mutation that must be refused (NaN or infinity, a
// duplicated key, binary junk, a word in a table of numbers) must not be read. The CLI case runs
// the executable on refused inputs: exit code 2, one line naming the file, nothing written.
// CRUSHLAB_FUZZ_CASES changes the count per kind (default 1,000), CRUSHLAB_FUZZ_CLI_CASES the
// executable's runs per kind (default 12), CRUSHLAB_FUZZ_SEED the mutations.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "../cli/cli_util.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/core/coco_rle.hpp"
#include "crushlab/imaging.hpp"
#include "crushlab/lab/score.hpp"
#include "crushlab/loop/measured.hpp"
#include "crushlab/loop/model_loop.hpp"
#include "crushlab/render.hpp"
#include "crushlab/sim.hpp"
#include "fuzz_mutate.hpp"

namespace fs = std::filesystem;
using crushlab::InputError;
using crushlab::fuzz::Mutation;
using crushlab::fuzz::TextKind;

namespace {

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

// A count from the environment (at least 1), or its default.
int env_count(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::max(1, std::atoi(v)) : fallback;
}

// CRUSHLAB_FUZZ_SEED: another set of mutations (the suite's own is 0).
std::uint64_t seed_offset() {
  const char* v = std::getenv("CRUSHLAB_FUZZ_SEED");
  return v ? std::strtoull(v, nullptr, 10) * 1000003ULL : 0;
}

// A private copy of the assets, so mutated files sit where the originals do and their relative
// paths resolve; plus the small inputs of the table and image kinds.
struct Sandbox {
  fs::path root, assets;
  Sandbox() {
    root = fs::temp_directory_path() / ("crushlab_fuzz_" + std::to_string(::getpid()));
    fs::remove_all(root);
    assets = root / "assets";
    fs::create_directories(root);
    fs::copy(CRUSHLAB_ASSETS_DIR, assets, fs::copy_options::recursive);
    std::string rows = "# x y z r (m)\n";
    for (int i = 0; i < 12; ++i) rows += std::to_string(0.01 * i) + " 0.0 " + std::to_string(0.001 * (i % 3)) + " 0.004\n";
    write(assets / "scenarios/spheres.txt", rows);
    const std::string head = "schema: 1\nname: fuzz\nseed: 1\nmaterials:\n  steel: {shear_modulus_pa: 7.0e10, poisson_ratio: 0.3, density_kg_m3: 7800}\n"
                             "pairs:\n  - {materials: [steel, steel], restitution: 0.5, static_friction: 0.3}\ntime:\n  duration_s: 1.0e-4\n";
    write(assets / "scenarios/sphere_file.yaml", head + "sphere_files:\n  - {file: fuzz_spheres.txt, material: steel}\n");
    write(assets / "scenarios/mesh_file.yaml", head + "spheres:\n  - {position_m: [0, 0, 0.01], radius_m: 0.002, material: steel}\n"
                                                      "walls:\n  - {type: mesh, name: plate, file: fuzz_mesh.obj, scale: 0.001, material: steel}\n");
    cv::Mat img(90, 120, CV_8UC1, cv::Scalar(20));
    cv::circle(img, {30, 40}, 12, cv::Scalar(200), -1);
    cv::circle(img, {80, 50}, 9, cv::Scalar(180), -1);
    std::vector<unsigned char> png;
    cv::imencode(".png", img, png);
    write(assets / "scenarios/tray.png", std::string(png.begin(), png.end()));
    // Its two discs as a label image and as COCO ground truth (what render writes beside a tray photo).
    cv::Mat labels(90, 120, CV_16UC1, cv::Scalar(0));
    cv::circle(labels, {30, 40}, 12, cv::Scalar(1), -1);
    cv::circle(labels, {80, 50}, 9, cv::Scalar(2), -1);
    cv::imencode(".png", labels, png);
    write(assets / "scenarios/tray_labels.png", std::string(png.begin(), png.end()));
    const auto rle = crushlab::core::coco::encode_labels(labels.ptr<std::uint16_t>(), labels.rows, labels.cols, 2);
    nlohmann::json anns = nlohmann::json::array();
    for (int k = 1; k <= 2; ++k)
      anns.push_back({{"id", k}, {"image_id", 1}, {"category_id", 1}, {"iscrowd", 0}, {"area", crushlab::core::coco::area(rle[k])},
                      {"segmentation", {{"size", {90, 120}}, {"counts", crushlab::core::coco::to_string(rle[k].counts)}}}});
    const nlohmann::json coco = {{"images", {{{"id", 1}, {"file_name", "tray.png"}, {"width", 120}, {"height", 90}, {"crushlab_mm_per_px", 0.1}}}},
                                 {"categories", {{{"id", 1}, {"name", "fragment"}}}}, {"annotations", anns}};
    write(assets / "scenarios/tray.coco.json", coco.dump(1));
    // A camera file as calibrate and render write it (OpenCV matrices).
    write(assets / "cameras/camera.yaml",
          "%YAML:1.0\n---\nimage_width: 1024\nimage_height: 768\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
          "   data: [ 2500., 0., 512., 0., 2500., 384., 0., 0., 1. ]\ndistortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
          "   data: [ -0.1, 0.01, 0., 0., 0. ]\nrotation_world_to_camera: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
          "   data: [ 1., 0., 0., 0., 0., -1., 0., 1., 0. ]\ntranslation_world_to_camera_m: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n"
          "   data: [ 0., 0.02, 0.3 ]\nnear_m: 0.01\nfar_m: 10.\n");
  }
  ~Sandbox() { fs::remove_all(root); }
};

struct Kind {
  std::string name;
  std::vector<std::string> seeds;   // relative to the sandbox's assets
  std::string mutated;              // the mutated file's name, beside the seed
  TextKind text;
  std::function<void(const Sandbox&, const fs::path&)> read;
  // Under the sanitizers (CRUSHLAB_SANITIZER_STAGE) a kind whose every case is costly runs a share of
  // the count: a campaign case loads its scenario once per condition (eight), each with the plate's
  // mesh through assimp, 0.24 s a case there against 8 ms in Release.
  int sanitizer_divisor = 1;
};

std::vector<Kind> kinds() {
  using namespace crushlab;
  return {
      {"scenario", {"scenarios/impact.yaml", "verification/bond_cantilever.yaml", "verification/chung_ooi_4_oblique.yaml"}, "fuzz_scenario.yaml", TextKind::Yaml,
       [](const Sandbox&, const fs::path& f) { sim::load_scenario(f, {}, std::nullopt, false); }},
      {"campaign", {"campaigns/paper.yaml", "campaigns/sensitivity.yaml"}, "fuzz_campaign.yaml", TextKind::Yaml,
       [](const Sandbox&, const fs::path& f) { sim::load_campaign(f, std::nullopt, false); }, 3},
      {"camera rig", {"cameras/highspeed.yaml", "cameras/tray.yaml"}, "fuzz_camera.yaml", TextKind::Yaml,
       [](const Sandbox&, const fs::path& f) { render::load_camera_rig(f); }},
      {"camera file", {"cameras/camera.yaml"}, "fuzz_camera_file.yaml", TextKind::Yaml,
       [](const Sandbox&, const fs::path& f) {
         imaging::CameraModel::load(f);
         render::load_camera_rig(f);
       }},
      {"sizing settings", {"imaging/sizing.yaml", "imaging/coins.yaml", "imaging/gravel.yaml"}, "fuzz_sizing.yaml", TextKind::Yaml,
       [](const Sandbox&, const fs::path& f) { imaging::load_sizing_params(f); }},
      {"loop settings", {"loop/loop.yaml", "loop/joint.yaml", "loop/paper_joint.yaml", "loop/savonnieres.yaml"}, "fuzz_loop.yaml", TextKind::Yaml,
       [](const Sandbox&, const fs::path& f) { loop::load_loop_settings(f); }},
      {"measured data", {"measured/paper.yaml", "measured/limestone.yaml", "measured/savonnieres.yaml", "measured/savonnieres_rate_bands.yaml"}, "fuzz_measured.yaml", TextKind::Yaml,
       [](const Sandbox&, const fs::path& f) { loop::load_measured(f); }},
      {"material test", {"material_tests/ucs.yaml", "material_tests/brazilian.yaml", "material_tests/tension.yaml", "material_tests/shpb.yaml"},
       "fuzz_material_test.yaml", TextKind::Yaml, [](const Sandbox&, const fs::path& f) { sim::load_material_test(f); }},
      {"measured strengths", {"measured/savonnieres_limestone/strength.csv"}, "fuzz_strength.csv", TextKind::Table,
       [](const Sandbox&, const fs::path& f) { sim::read_measured_strengths(f); }},
      {"sphere file", {"scenarios/spheres.txt"}, "fuzz_spheres.txt", TextKind::Table,
       [](const Sandbox& b, const fs::path&) { sim::load_scenario(b.assets / "scenarios/sphere_file.yaml", {}, std::nullopt, false); }},
      {"mesh", {"meshes/plate.obj"}, "../scenarios/fuzz_mesh.obj", TextKind::Table,
       [](const Sandbox& b, const fs::path&) { sim::load_scenario(b.assets / "scenarios/mesh_file.yaml", {}, std::nullopt, false); }},
      {"coco truth", {"scenarios/tray.coco.json"}, "fuzz_coco.json", TextKind::Yaml,
       [](const Sandbox& b, const fs::path& f) {
         lab::ScoreOptions so;
         so.truth = f;
         so.masks = b.assets / "scenarios/tray_labels.png";
         so.out_dir = b.root / "score_out";
         so.replace_outputs = true;
         lab::score_command(so);
       }},
      {"image", {"scenarios/tray.png"}, "fuzz_image.png", TextKind::Binary,
       [](const Sandbox& b, const fs::path& f) {
         imaging::SizeOptions so;
         so.input = f;
         so.mm_per_px = 0.1;
         so.out_dir = b.root / "size_out";
         so.replace_outputs = true;
         imaging::size_command(so);
       }},
  };
}

// The message's kind: digits and quoted values dropped, so "expected > 0, got -1" counts once.
std::string error_kind(const InputError& e) {
  std::string s = e.key() + ": ";
  bool quoted = false;
  for (char c : e.expected()) {
    if (c == '\'') quoted = !quoted;
    else if (!quoted && !std::isdigit(static_cast<unsigned char>(c))) s += c;
  }
  return s;
}

}  // namespace

TEST(Fuzz_Inputs, EveryMutationReadOrRefusedInOneLineNamingTheFile) {
  const Sandbox box;
  const int n_all = env_count("CRUSHLAB_FUZZ_CASES", 1000);
  const bool sanitizers = std::getenv("CRUSHLAB_SANITIZER_STAGE") != nullptr;
  int total = 0, refused_total = 0;
  std::set<std::string> distinct_total;
  for (size_t k = 0; const Kind& kind : kinds()) {
    std::mt19937_64 rng(0xC0FFEE + 7919 * k++ + seed_offset());
    const int n = sanitizers ? std::max(1, n_all / kind.sanitizer_divisor) : n_all;
    const auto started = std::chrono::steady_clock::now();
    int refused = 0, must = 0;
    std::set<std::string> distinct;
    std::vector<std::string> bad;
    for (int c = 0; c < n; ++c) {
      const fs::path seed = box.assets / kind.seeds[c % kind.seeds.size()];
      const fs::path file = (seed.parent_path() / kind.mutated).lexically_normal();
      const std::string base = kind.text == TextKind::Binary ? read(seed) : crushlab::fuzz::strip_comments(read(seed));
      const Mutation m = crushlab::fuzz::mutate(base, kind.text, rng);
      write(file, m.text);
      must += m.must_refuse;
      const std::string where = kind.name + " case " + std::to_string(c) + " (" + seed.filename().string() + ", " + m.what + "): ";
      try {
        kind.read(box, file);
        if (m.must_refuse) bad.push_back(where + "read, but must be refused");
      } catch (const InputError& e) {
        ++refused;
        distinct.insert(error_kind(e));
        distinct_total.insert(kind.name + " " + error_kind(e));
        const std::string msg = e.what();
        if (msg.find('\n') != std::string::npos) bad.push_back(where + "a message of several lines: " + msg);
        if (!fs::path(e.file()).is_absolute() && e.file().rfind("--", 0) != 0 && e.file().find(box.root.string()) == std::string::npos)
          bad.push_back(where + "the message names no file of the input: " + msg);
        if (e.file().find(box.root.string()) == std::string::npos && e.file().rfind("--", 0) != 0)
          bad.push_back(where + "the message names a file outside the input: " + msg);
      } catch (const std::exception& e) {
        bad.push_back(where + "not an InputError: " + e.what());
      }
    }
    total += n;
    refused_total += refused;
    std::printf("[fuzz] %-16s %d cases: %d refused (%d had to be), %d read; %zu distinct errors; %.1f s\n", kind.name.c_str(), n, refused, must, n - refused,
                distinct.size(), std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
    for (size_t i = 0; i < bad.size() && i < 15; ++i) ADD_FAILURE() << bad[i];
    EXPECT_TRUE(bad.empty()) << kind.name << ": " << bad.size() << " of " << n << " cases failed";
  }
  std::printf("[fuzz] all kinds: %d cases, %d refused, %zu distinct errors\n", total, refused_total, distinct_total.size());
}

// The executable on inputs that must be refused: exit code 2, one line naming the file, nothing written.
TEST(Fuzz_Cli, RefusedInOneLineExitTwoAndNothingWritten) {
  const Sandbox box;
  struct Case {
    std::string seed, mutated, args;  // args: %F the mutated file, %O the output folder
    TextKind text;
  };
  const std::vector<Case> cli{
      {"scenarios/impact.yaml", "fuzz_scenario.yaml", "run %F --out %O --quiet", TextKind::Yaml},
      {"scenarios/spheres.txt", "fuzz_spheres.txt", "run " + (box.assets / "scenarios/sphere_file.yaml").string() + " --out %O --quiet", TextKind::Table},
      {"campaigns/paper.yaml", "fuzz_campaign.yaml", "campaign %F --out %O", TextKind::Yaml},
      {"imaging/sizing.yaml", "fuzz_sizing.yaml", "size " + (box.assets / "scenarios/tray.png").string() + " --scale-mm-per-px 0.1 --sizing %F --out %O",
       TextKind::Yaml},
      {"scenarios/tray.png", "fuzz_image.png", "size %F --scale-mm-per-px 0.1 --out %O", TextKind::Binary},
      {"scenarios/tray.coco.json", "fuzz_coco.json", "score --truth %F --masks " + (box.assets / "scenarios/tray_labels.png").string() + " --out %O",
       TextKind::Yaml},
  };
  const int per_kind = env_count("CRUSHLAB_FUZZ_CLI_CASES", 12);
  int runs = 0;
  for (size_t k = 0; k < cli.size(); ++k) {
    std::mt19937_64 rng(0xBADC0DE + k + seed_offset());
    const fs::path seed = box.assets / cli[k].seed, file = seed.parent_path() / cli[k].mutated, out = box.root / "cli_out";
    const std::string base = cli[k].text == TextKind::Binary ? read(seed) : crushlab::fuzz::strip_comments(read(seed));
    for (int found = 0, tries = 0; found < per_kind && tries < 2000; ++tries) {
      const Mutation m = crushlab::fuzz::mutate(base, cli[k].text, rng);
      if (!m.must_refuse) continue;
      ++found;
      ++runs;
      write(file, m.text);
      std::string args = cli[k].args;
      args.replace(args.find("%O"), 2, out.string());
      if (const auto f = args.find("%F"); f != std::string::npos) args.replace(f, 2, file.string());
      fs::remove_all(out);
      const e2e::Result r = e2e::crushlab(args);
      const std::string what = cli[k].seed + " (" + m.what + "): ";
      EXPECT_EQ(r.code, 2) << what << r.output;
      EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << what << r.output;
      EXPECT_NE(r.output.find(file.filename().string()), std::string::npos) << what << r.output;
      EXPECT_FALSE(fs::exists(out)) << what << "wrote " << out;
    }
  }
  std::printf("[fuzz] CLI: %d refused inputs run through the executable\n", runs);
}
