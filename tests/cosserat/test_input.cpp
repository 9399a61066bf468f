// Bad input gives gouge::InputError naming file, key, value and allowed range.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "cosserat/params.h"
#include "common/input_error.h"

namespace gouge::cosserat {
namespace {

const std::string kExample = std::string(GOUGE_SOURCE_DIR) + "/data/cosserat/example_params.json";

std::string WriteVariant(const std::string& name, const std::function<void(nlohmann::json&)>& edit) {
  std::ifstream in(kExample);
  nlohmann::json j = nlohmann::json::parse(in);
  edit(j);
  const std::string path = ::testing::TempDir() + "/" + name + ".json";
  std::ofstream(path) << j.dump(1);
  return path;
}

void ExpectError(const std::string& path, const std::string& key, const std::string& value) {
  try {
    LoadParams(path, nullptr);
    FAIL() << "no error for " << key;
  } catch (const gouge::InputError& e) {
    EXPECT_EQ(e.source(), path);
    EXPECT_EQ(e.key(), key);
    EXPECT_EQ(e.value(), value);
    EXPECT_FALSE(e.allowed().empty());
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos);
  }
}

TEST(CosseratInput, ExampleParamsLoadAndResolve) {
  std::vector<std::string> warnings;
  const ParamsFile p = LoadParams(kExample, &warnings);
  EXPECT_TRUE(warnings.empty());
  const LayerSetup s = MakeSetup(p, SolverSettings{}, nullptr);
  EXPECT_DOUBLE_EQ(s.height, 2.5e-3);
  EXPECT_DOUBLE_EQ(s.normal_stress, 1e7);
  EXPECT_EQ(s.cells, 100);  // h = R/4
  EXPECT_EQ(s.rotation_bottom, RotationBc::kFollow);  // eta_omega = 0.8 > 0.7
  EXPECT_NEAR(s.material.BendingModulus(), 4 * 2e9 * 1e-8, 1e-9);
}

TEST(CosseratInput, MissingOutOfRangeNullAndWrongUnitAreRejected) {
  ExpectError(WriteVariant("missing", [](nlohmann::json& j) { j.erase("G"); }), "G", "(missing)");
  ExpectError(WriteVariant("range", [](nlohmann::json& j) { j["mu_peak"]["value"] = 3.5; }), "mu_peak", "3.5");
  ExpectError(WriteVariant("negative", [](nlohmann::json& j) { j["K"]["value"] = -1.0; }), "K", "-1");
  // null is how `gouge homogenize` writes a value it could not measure: it counts as absent
  ExpectError(WriteVariant("null", [](nlohmann::json& j) { j["R"]["value"] = nullptr; }), "R", "(missing)");
  ExpectError(WriteVariant("unit", [](nlohmann::json& j) { j["G"]["unit"] = "GPa"; }), "G.unit", "GPa");
  ExpectError(WriteVariant("order", [](nlohmann::json& j) { j["mu_ss"]["value"] = 0.7; }), "mu_ss", "0.7");
}

TEST(CosseratInput, NanInTheFileIsRejected) {
  const std::string path = ::testing::TempDir() + "/nan.json";
  std::ofstream(path) << "{\"G\": {\"value\": NaN, \"unit\": \"Pa\"}}";
  try {
    LoadParams(path, nullptr);
    FAIL();
  } catch (const gouge::InputError& e) {
    EXPECT_EQ(e.source(), path);
  }
}

TEST(CosseratInput, SolverSettingsRejectUnknownKeysAndBadValues) {
  const std::string path = ::testing::TempDir() + "/bad.toml";
  std::ofstream(path) << "[loading]\ndgamma = 0.5\n";
  try {
    LoadSolverSettings(path);
    FAIL();
  } catch (const gouge::InputError& e) {
    EXPECT_EQ(e.key(), "loading.dgamma");
    EXPECT_EQ(e.value(), "0.5");
  }
  std::ofstream(path) << "[loading]\ndgama = 1e-4\n";
  try {
    LoadSolverSettings(path);
    FAIL();
  } catch (const gouge::InputError& e) {
    EXPECT_EQ(e.key(), "loading.dgama");
  }
  const SolverSettings ok = LoadSolverSettings(std::string(GOUGE_SOURCE_DIR) + "/data/cosserat/solver.toml");
  EXPECT_EQ(ok.cells, 100);
  EXPECT_DOUBLE_EQ(ok.control.dgamma_max, 1e-3);
}

}  // namespace
}  // namespace gouge::cosserat
