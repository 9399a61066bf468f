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

// The record decides the problem and the optional laws: H0, P, V, strain; the plate spin against the
// layer's largest locks the rotation whatever eta_omega says; mu(I) and two mechanisms only when given.
TEST(CosseratInput, RecordGivesTheProblemTheRotationAndTheLaws) {
  const std::string path = WriteVariant("problem", [](nlohmann::json& j) {
    j["V"] = {{"value", 2e-3}, {"unit", "m/s"}};
    j["strain_stage"] = {{"value", 2.5}, {"unit", "1"}};
    j["spin_ratio_plates"] = {{"value", 0.2}, {"unit", "1"}};
    j["mu_rho"] = {{"value", 0.2}, {"unit", "1"}};
  });
  std::vector<Stage> stages;
  const LayerSetup s = MakeSetup(LoadParams(path, nullptr), SolverSettings{}, &stages);
  ASSERT_EQ(stages.size(), 1u);
  EXPECT_DOUBLE_EQ(stages[0].velocity, 2e-3);
  EXPECT_DOUBLE_EQ(stages[0].strain, 2.5);
  EXPECT_EQ(s.rotation_bottom, RotationBc::kLocked);  // eta_omega = 0.8, but the plates barely spin
  EXPECT_FALSE(s.material.rate_law);
  EXPECT_FALSE(s.material.two_mechanism);  // auto: the single surface
  SolverSettings two;
  two.mechanisms = "two";
  EXPECT_TRUE(MakeSetup(LoadParams(path, nullptr), two, nullptr).material.two_mechanism);
  SolverSettings given;
  given.velocity = 1e-5;
  given.strain_max = 0.5;
  MakeSetup(LoadParams(path, nullptr), given, &stages);
  EXPECT_DOUBLE_EQ(stages[0].velocity, 1e-5);  // the settings override the record
  EXPECT_DOUBLE_EQ(stages[0].strain, 0.5);
  // a mu(I) law with a key missing is refused, naming it
  const std::string partial = WriteVariant("rate", [](nlohmann::json& j) {
    j["mu_I_s"] = {{"value", 0.4}, {"unit", "1"}};
    j["mu_I_2"] = {{"value", 0.9}, {"unit", "1"}};
    j["rho_s"] = {{"value", 2650}, {"unit", "kg/m^3"}};
  });
  try {
    MakeSetup(LoadParams(partial, nullptr), SolverSettings{}, nullptr);
    FAIL() << "accepted a Jop law without I_0";
  } catch (const gouge::InputError& e) {
    EXPECT_EQ(e.key(), "I_0");
  }
  const std::string full = WriteVariant("rate_full", [](nlohmann::json& j) {
    j["mu_I_s"] = {{"value", 0.4}, {"unit", "1"}};
    j["mu_I_2"] = {{"value", 0.9}, {"unit", "1"}};
    j["I_0"] = {{"value", 0.003}, {"unit", "1"}};
    j["rho_s"] = {{"value", 2650}, {"unit", "kg/m^3"}};
  });
  const LayerSetup r = MakeSetup(LoadParams(full, nullptr), SolverSettings{}, nullptr);
  EXPECT_TRUE(r.material.rate_law);
  EXPECT_DOUBLE_EQ(r.material.mu_of_i.Value(0.003, nullptr), 0.65);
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
