// Every key table of gouge (the scene, its stages, the cosserat solver settings and params.json entries,
// the params.json format homogenize writes) is well formed: unique paths, min <= max, and each declared
// default passes its own declaration's check.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "common/key_schema.h"
#include "cosserat/params.h"
#include "dem/scene_schema.h"
#include "homogenize/parameter_export.h"

namespace gouge {
namespace {

void ExpectWellFormed(std::span<const KeyDecl> keys, const char* table) {
  ASSERT_FALSE(keys.empty()) << table;
  std::set<std::string> paths;
  for (const KeyDecl& d : keys) {
    EXPECT_TRUE(paths.insert(d.path).second) << table << ": " << d.path << " declared twice";
    EXPECT_LE(d.min, d.max) << table << ": " << d.path;
    EXPECT_FALSE(std::string(d.help).empty()) << table << ": " << d.path << " has no help";
    if (d.default_value != kRequired && !std::string(d.default_value).empty()) {
      EXPECT_NO_THROW(DefaultValue(d)) << table << ": " << d.path << " default " << d.default_value;
    }
  }
}

TEST(DeclaredKeys, EveryTableIsWellFormed) {
  ExpectWellFormed(dem::SceneKeys(), "scene");
  ExpectWellFormed(dem::StageKeys(), "scene stages");
  ExpectWellFormed(cosserat::SolverSettingsKeys(), "cosserat solver settings");
  ExpectWellFormed(cosserat::SolverStageKeys(), "cosserat stages");
  ExpectWellFormed(cosserat::ParamsJsonKeys(), "cosserat params.json");
  ExpectWellFormed(homogenize::ParameterTable(), "params.json format");
}

TEST(DeclaredKeys, TheLayerReadsOnlyKeysOfTheParamsJsonFormat) {
  for (const KeyDecl& d : cosserat::ParamsJsonKeys()) {
    double factor = 1.0;
    const KeyDecl* format = FindKey(homogenize::ParameterTable(), d.path, &factor, false);
    // K0 and eta_omega are the means of the format's per-direction and per-plate entries
    if (std::string(d.path) == "K0" || std::string(d.path) == "eta_omega" || std::string(d.path) == "P" ||
        std::string(d.path) == "H0") {
      continue;
    }
    ASSERT_NE(format, nullptr) << d.path << " is read by cosserat/ but not a key homogenize writes";
    EXPECT_STREQ(format->unit, d.unit) << d.path;
  }
}

}  // namespace
}  // namespace gouge
