// Scene parsing and validation: the shipped scenes parse to the paper's numbers; every kind of bad
// input gives one InputError naming the key and what is allowed.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dem/scene.h"
#include "common/input_error.h"
#include "dem/time_step.h"
#include "tests/dem/scene_fixture.h"

namespace gouge::dem {
namespace {

using testing::BaseSceneText;
using testing::Replace;

TEST(Scene, PaperSceneHasThePapersNumbers) {
  const Scene s = ParseSceneFile(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/paper.toml");
  EXPECT_DOUBLE_EQ(s.lx, 4e-3);
  EXPECT_DOUBLE_EQ(s.ly, 6e-3);
  EXPECT_DOUBLE_EQ(s.lz, 2.4e-3);
  EXPECT_EQ(s.count, 2500);
  ASSERT_EQ(s.radii.size(), 3u);
  EXPECT_DOUBLE_EQ(s.radii[0], 0.2e-3);
  EXPECT_DOUBLE_EQ(s.material.youngs_modulus, 70e9);
  EXPECT_DOUBLE_EQ(s.material.density, 2e6);
  EXPECT_DOUBLE_EQ(s.material.rolling_friction, 0.5);
  EXPECT_DOUBLE_EQ(s.material.rolling_damping, 0.5);
  EXPECT_DOUBLE_EQ(s.dt, 1.5e-6);
  ASSERT_EQ(s.stages.size(), 4u);
  EXPECT_DOUBLE_EQ(s.stages[0].normal_stress, 10e6);
  EXPECT_DOUBLE_EQ(s.stages[1].velocity, 100e-6);
  EXPECT_DOUBLE_EQ(s.stages[3].velocity, 1000e-6);
  EXPECT_DOUBLE_EQ(s.stages[3].normal_stress, 10e6);  // inherited from the compress stage
  // default sawtooth: 7 teeth over 4 mm (lx / round(lx / (1.5 d_max))), equilateral
  EXPECT_NEAR(s.tooth_width, 4e-3 / 7, 1e-15);
  EXPECT_NEAR(s.tooth_height, 4e-3 / 7 * std::sqrt(3.0) / 2, 1e-15);
  // 2500 grains from the mass fractions 14/29/57 % of radii 0.2/0.15/0.1 mm
  const auto counts = GrainsPerClass(s);
  EXPECT_EQ(counts[0] + counts[1] + counts[2], 2500);
  double m[3], mt = 0;
  for (int k = 0; k < 3; ++k) mt += m[k] = counts[k] * std::pow(s.radii[k], 3);
  EXPECT_NEAR(m[0] / mt, 0.14, 0.005);
  EXPECT_NEAR(m[1] / mt, 0.29, 0.005);
  EXPECT_NEAR(m[2] / mt, 0.57, 0.005);
  EXPECT_DOUBLE_EQ(s.d50(), 0.2e-3);
}

TEST(Scene, RayleighStepMatchesTheLiggghtsRule) {
  Material m;
  m.youngs_modulus = 70e9;
  m.poisson_ratio = 0.3;
  m.density = 2e6;
  // pi r sqrt(rho/G) / (0.1631 nu + 0.8766) by hand: G = 26.923 GPa
  const double expected = M_PI * 1e-4 * std::sqrt(2e6 / (70e9 / 2.6)) / (0.1631 * 0.3 + 0.8766);
  EXPECT_NEAR(RayleighTimeStep(1e-4, m), expected, 1e-18);
  EXPECT_NEAR(expected, 2.926e-6, 1e-9);
}

TEST(Scene, ResolvedSceneParsesBackToTheSameScene) {
  const Scene a = ParseSceneFile(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/paper.toml");
  const Scene b = ParseSceneText(ResolvedSceneToml(a), "resolved.toml");
  EXPECT_EQ(ResolvedSceneToml(b).substr(ResolvedSceneToml(b).find("[scene]")),
            ResolvedSceneToml(a).substr(ResolvedSceneToml(a).find("[scene]")));
}

TEST(Scene, UnitAliasesConvertToSi) {
  const Scene s = ParseSceneText(Replace(BaseSceneText(), "lx = 0.01", "lx_mm = 10.0"), "t.toml");
  EXPECT_DOUBLE_EQ(s.lx, 0.01);
  const Scene t = ParseSceneText(Replace(BaseSceneText(), "normal_stress = 1.0e6", "normal_stress_mpa = 1.0"), "t.toml");
  EXPECT_DOUBLE_EQ(t.stages[0].normal_stress, 1e6);
}

TEST(Scene, RotationSchemeNeedsTheTangentialSpring) {
  std::string text = Replace(BaseSceneText(), "tangential_friction = true", "tangential_friction = false");
  text = Replace(text, "friction = 0.5\n", "");
  text = Replace(text, "dt = 1.0e-8", "dt = 1.0e-8\nrotation = \"stable\"");
  try {
    ParseSceneText(text, "bad.toml");
    FAIL() << "accepted time.rotation without effects.tangential_friction";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "time.rotation") << e.what();
    EXPECT_NE(std::string(e.what()).find("effects.tangential_friction"), std::string::npos) << e.what();
  }
  const Scene ok = ParseSceneText(Replace(BaseSceneText(), "dt = 1.0e-8", "dt = 1.0e-8\nrotation = \"stable\""), "ok.toml");
  EXPECT_EQ(ok.rotation_scheme, RotationScheme::kStable);
  EXPECT_NE(ResolvedSceneToml(ok).find("rotation = \"stable\""), std::string::npos);
  EXPECT_EQ(ParseSceneText(BaseSceneText(), "default.toml").rotation_scheme, RotationScheme::kExplicit);
}

TEST(Scene, StableTranslationNeedsTheStableRotation) {
  const std::string both = Replace(BaseSceneText(), "dt = 1.0e-8", "dt = 1.0e-8\nrotation = \"stable\"\ntranslation = \"stable\"");
  const Scene ok = ParseSceneText(both, "ok.toml");
  EXPECT_EQ(ok.translation_scheme, TranslationScheme::kStable);
  EXPECT_NE(ResolvedSceneToml(ok).find("translation = \"stable\""), std::string::npos);
  // the resolved scene parses back to the same scheme (run folders' scene.toml, resume)
  EXPECT_EQ(ParseSceneText(ResolvedSceneToml(ok), "resolved.toml").translation_scheme, TranslationScheme::kStable);
  EXPECT_EQ(ParseSceneText(BaseSceneText(), "default.toml").translation_scheme, TranslationScheme::kExplicit);
  try {
    ParseSceneText(Replace(both, "rotation = \"stable\"", "rotation = \"explicit\""), "bad.toml");
    FAIL() << "accepted time.translation = stable with the explicit rotation";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "time.translation") << e.what();
    EXPECT_NE(std::string(e.what()).find("time.rotation"), std::string::npos) << e.what();
  }
}

struct BadCase {
  const char* name;
  const char* from;
  const char* to;
  const char* key;      // expected in the error's key
  const char* allowed;  // expected in the error's text
};

class BadScene : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScene, GivesOneClearError) {
  const BadCase& c = GetParam();
  const std::string text = Replace(BaseSceneText(), c.from, c.to);
  try {
    ParseSceneText(text, "bad.toml");
    FAIL() << "accepted: " << c.name;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.toml"), std::string::npos) << what;
    EXPECT_NE(e.key().find(c.key), std::string::npos) << what;
    EXPECT_NE(what.find(c.allowed), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Validation, BadScene,
    ::testing::Values(
        BadCase{"unknown key", "seed = 7", "seed = 7\ncolour = 3", "scene.colour", "unknown key"},
        BadCase{"misspelt key", "poisson_ratio = 0.3", "poison_ratio = 0.3", "material.poison_ratio",
                "did you mean 'material.poisson_ratio'"},
        BadCase{"unknown table", "[plates]", "[platez]", "platez.roughness", "unknown key"},
        BadCase{"wrong type", "count = 2", "count = \"two\"", "particles.count", "wrong type"},
        BadCase{"NaN", "density = 2500.0", "density = nan", "material.density", "not a finite number"},
        BadCase{"infinite", "youngs_modulus = 7.0e10", "youngs_modulus = inf", "material.youngs_modulus",
                "not a finite number"},
        BadCase{"negative radius", "radii = [0.001]", "radii = [-0.001]", "particles.radii", "(0, inf)"},
        BadCase{"zero radius", "radii = [0.001]", "radii = [0.0]", "particles.radii", "(0, inf)"},
        BadCase{"poisson out of range", "poisson_ratio = 0.3", "poisson_ratio = 0.7", "material.poisson_ratio",
                "[0, 0.5)"},
        BadCase{"fractions do not sum to one", "mass_fractions = [1.0]", "mass_fractions = [0.9]",
                "particles.mass_fractions", "must sum to 1"},
        BadCase{"fractions and radii differ", "mass_fractions = [1.0]", "mass_fractions = [0.5, 0.5]",
                "particles.mass_fractions", "one entry per radius"},
        BadCase{"parameter of a disabled effect", "friction = 0.5", "friction = 0.5\nrolling_friction = 0.3",
                "material.rolling_friction", "effects.rolling_resistance = true"},
        BadCase{"restitution without damping", "friction = 0.5", "friction = 0.5\nrestitution = 0.9",
                "material.restitution", "effects.normal_damping"},
        BadCase{"enabled effect without its parameter", "rolling_resistance = false", "rolling_resistance = true",
                "material.rolling_friction", "required"},
        BadCase{"rolling damping without rolling", "rolling_damping = false", "rolling_damping = true",
                "effects.rolling_damping", "needs effects.rolling_resistance"},
        BadCase{"more grains than fit", "count = 2", "count = 200000", "particles.count", "more grains than fit"},
        BadCase{"box too small", "lz = 0.01", "lz = 0.004", "box.lz", "too small for the grains"},
        BadCase{"teeth do not tile", "roughness = \"flat\"", "roughness = \"sawtooth\"\ntooth_width = 0.003",
                "plates.tooth_width", "must tile box.lx"},
        BadCase{"tooth size on flat plates", "roughness = \"flat\"", "roughness = \"flat\"\ntooth_height = 0.001",
                "plates.tooth_height", "only for plates.roughness"},
        BadCase{"unknown roughness", "roughness = \"flat\"", "roughness = \"bumpy\"", "plates.roughness",
                "one of {sawtooth,flat}"},
        BadCase{"dt above the hard bound", "dt = 1.0e-8", "dt = 1.0e-5", "time.dt", "of the Rayleigh step"},
        BadCase{"both dt and fraction", "dt = 1.0e-8", "dt = 1.0e-8\ndt_rayleigh_fraction = 0.2", "time.dt",
                "exactly one of"},
        BadCase{"shear before compression", "type = \"compress\"\nnormal_stress = 1.0e6",
                "type = \"shear\"\nvelocity = 0.001\nstrain = 0.1", "stages[0].type", "needs a compress stage"},
        BadCase{"shear key in a compress stage", "normal_stress = 1.0e6", "normal_stress = 1.0e6\nvelocity = 0.1",
                "stages[0].velocity", "only allowed in a shear stage"},
        BadCase{"compress without stress", "normal_stress = 1.0e6", "tolerance = 0.01", "stages[0].normal_stress",
                "required"},
        BadCase{"stage type unknown", "type = \"compress\"", "type = \"squeeze\"", "stages.type",
                "one of {compress,shear}"},
        BadCase{"same key twice through an alias", "lx = 0.01", "lx = 0.01\nlx_mm = 10.0", "box.lx", "given twice"},
        BadCase{"missing required key", "lx = 0.01\n", "", "box.lx", "required"},
        BadCase{"integer count not whole", "count = 2", "count = 2.5", "particles.count", "wrong type"},
        BadCase{"syntax error", "[box]", "[box", "(syntax)", "not valid TOML"},
        // toml11 3.7.1 read past its buffer on this (found by the fuzzer): an invalid byte in a literal string
        BadCase{"invalid UTF-8 in a literal string", "[box]", "[box]\nname = 'ab\xff'", "(syntax)", "is not UTF-8"},
        BadCase{"dashpot scheme without the dashpot", "dt = 1.0e-8", "dt = 1.0e-8\nrolling_dashpot = \"stable\"",
                "time.rolling_dashpot", "effects.rolling_damping"},
        BadCase{"rotation scheme unknown", "dt = 1.0e-8", "dt = 1.0e-8\nrotation = \"implicit\"", "time.rotation",
                "one of {explicit,stable}"},
        BadCase{"translation scheme unknown", "dt = 1.0e-8", "dt = 1.0e-8\ntranslation = \"implicit\"",
                "time.translation", "one of {explicit,stable}"},
        BadCase{"stable translation without the stable rotation", "dt = 1.0e-8",
                "dt = 1.0e-8\ntranslation = \"stable\"", "time.translation", "needs time.rotation = \"stable\""},
        BadCase{"guard threshold zero", "[time]", "[guards]\nmax_energy_drift = 0.0\n\n[time]",
                "guards.max_energy_drift", "(0, inf)"},
        BadCase{"guard threshold NaN", "[time]", "[guards]\nmax_spin_ratio = nan\n\n[time]", "guards.max_spin_ratio",
                "not a finite number"},
        BadCase{"guard key misspelt", "[time]", "[guards]\nstop_on_gaurd = true\n\n[time]", "guards.stop_on_gaurd",
                "did you mean 'guards.stop_on_guard'"}),
    [](const auto& param_info) {
      std::string n = param_info.param.name;
      for (char& ch : n) if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n;
    });

TEST(Scene, MissingFileIsASceneError) {
  EXPECT_THROW(ParseSceneFile("/nonexistent/scene.toml"), InputError);
}

}  // namespace
}  // namespace gouge::dem
