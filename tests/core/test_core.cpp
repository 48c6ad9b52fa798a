// core/: the settings reader (unknown keys refused with the allowed list, file:line:key), the key
// check for files another parser reads, and atomic writes (no temporary left on failure).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "crushlab/core.hpp"

using namespace crushlab;

namespace {
std::filesystem::path scratch(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("crushlab_core_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d / name;
}
}  // namespace

TEST(Core_SettingsReader, UnknownKeyIsRefusedWithFileLineAndAllowedKeys) {
  const YAML::Node root = core::load_yaml_text("alpha: 1\nbeta:\n  gamma: 2\n  delta: 3\n", "s.yaml");
  const core::SettingsReader r("s.yaml");
  EXPECT_NO_THROW(r.keys(root, "", {"alpha", "beta"}));
  try {
    r.keys(root["beta"], "beta", {"gamma", "epsilon"});
    FAIL() << "an unknown key was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "s.yaml");
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.key(), "beta.delta");
    EXPECT_NE(e.expected().find("expected one of: gamma, epsilon"), std::string::npos) << e.what();
  }
}

TEST(Core_SettingsReader, NumbersAreTypedAndChecked) {
  const YAML::Node root = core::load_yaml_text("a: 2.5\nb: x\nc: .nan\nn: 3\nf: 3.5\nl: [1, 2, -1]\n", "n.yaml");
  const core::SettingsReader r("n.yaml");
  EXPECT_EQ(r.number(root, "", "a", std::nullopt, core::kPositive, "> 0"), 2.5);
  EXPECT_THROW(r.number(root, "", "b", std::nullopt, nullptr, ""), InputError);
  EXPECT_THROW(r.number(root, "", "c", std::nullopt, nullptr, ""), InputError);  // NaN is never a value
  EXPECT_THROW(r.number(root, "", "missing", std::nullopt, nullptr, ""), InputError);
  EXPECT_EQ(r.number(root, "", "missing", 7.0, nullptr, ""), 7.0);
  EXPECT_EQ(r.integer(root, "", "n", std::nullopt, 0, 10), 3);
  EXPECT_THROW(r.integer(root, "", "f", std::nullopt, 0, 10), InputError);  // 3.5 is not an integer
  EXPECT_THROW(r.numbers(root["l"], "l", core::kNonNegative, ">= 0"), InputError);
  try {
    r.numbers(root["l"], "l", core::kNonNegative, ">= 0");
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "l.2");
  }
}

TEST(Core_SettingsReader, MissingFileAndBadYamlNameTheFile) {
  EXPECT_THROW(core::load_yaml_file("/nonexistent/x.yaml", "scenario file"), InputError);
  const auto f = scratch("bad.yaml");
  std::ofstream(f) << "a: [1, 2\nb: 3\n";
  try {
    core::load_yaml_file(f, "scenario file");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), f.string());
    EXPECT_GT(e.line(), 0);
  }
}

TEST(Core_SettingsReader, KeysOfAnotherParsersFileAreCheckedWithTheirLine) {
  const auto f = scratch("fs.yaml");
  std::ofstream(f) << "%YAML:1.0\n---\nthreshold: otsu\n# comment\ndark_object: 1\n";
  EXPECT_EQ(core::line_of_key(f, "dark_object"), 5);
  EXPECT_EQ(core::line_of_key(f, "dark"), 0);
  EXPECT_NO_THROW(core::refuse_unknown_keys(f, {"threshold"}, {"threshold", "dark_objects"}));
  try {
    core::refuse_unknown_keys(f, {"threshold", "dark_object"}, {"threshold", "dark_objects"});
    FAIL() << "a misspelt key was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 5);
    EXPECT_EQ(e.key(), "dark_object");
    EXPECT_NE(e.expected().find("dark_objects"), std::string::npos);
  }
}

TEST(Core_AtomicWrite, WritesWholeFilesAndLeavesNoTemporaryOnFailure) {
  const auto f = scratch("out/a.json");
  write_json_atomic(f, {{"x", 1}});
  std::ifstream in(f);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "{\n  \"x\": 1\n}\n");
  // A target that is a directory: rename fails; the temporary must be gone.
  const auto dir = scratch("out/adir");
  std::filesystem::create_directories(dir / "inside");
  EXPECT_THROW(write_file_atomic(dir, "text"), std::runtime_error);
  for (const auto& e : std::filesystem::directory_iterator(dir.parent_path()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}
