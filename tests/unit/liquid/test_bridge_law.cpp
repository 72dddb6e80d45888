// The bridge law of the pendular model (liquid::BridgeLaw, src/liquid/bridge_law.cpp): capillary
// force, rupture distance and V_max, built as the simulation builds it, from a scene's liquid
// section (scene::parse_scene -> LiquidSpec) and, for the accurate mode, the default table.
//
// References (chapter: Sec. 3.2 of the chapter the code follows, Eq. 4-5):
// - Willett, Adams, Johnson, Seville, "Capillary bridges between two spherical bodies",
//   Langmuir 16 (2000) 9396. Eq. (12)-(13): F = 2 pi R gamma cos(theta) / (1 + 2.1 S^ + 10 S^^2)
//   with S^ = (S/2) sqrt(R/V), S/2 the HALF separation; R the harmonic mean 2 R1 R2 / (R1 + R2)
//   for unequal spheres (Derjaguin). Eq. (15): rupture at the full separation
//   S_c = R (1 + theta/2) (V*^(1/3) + 0.1 V*^(2/3)), V* = V/R^3.
//   The test below codes Eq. (12) in that half-separation form; the code writes the same law in
//   the full gap (1 + 1.05 S + 2.5 S^2, S = s sqrt(R/V), as Herminghaus 2005, Adv. Phys. 54,
//   Eq. 7), so the two share no expression.
// - Lian, Thornton, Adams, J. Colloid Interface Sci. 161 (1993) 138: s_c = (1 + theta/2) V^(1/3),
//   the leading term of Willett's Eq. (15). The code implements Willett's refined form (chapter
//   Eq. 5, parameter table and docs/ARCHITECTURE.md), which the test pins down against Lian's.
//
// Not here: "no force beyond rupture". BridgeLaw::force has no cut-off at s_c (closed form: it
// continues Willett's expression; table: it clamps the gap to s_c). A bridge beyond s_c is removed
// by the rupture kernel (pendular::mark_ruptures, src/liquid/pendular/pendular_kernels.cpp), after
// which the pair gets no cohesion; tests/unit/liquid/test_redistribution.cpp covers it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <random>
#include <string>

#include "wetcd/core/errors.hpp"
#include "wetcd/liquid/bridge_law.hpp"
#include "wetcd/liquid/bridge_table.hpp"
#include "wetcd/liquid/young_laplace.hpp"
#include "wetcd/scene/scene.hpp"

using namespace wetcd;
using namespace wetcd::liquid;

namespace {

constexpr double kPi = std::numbers::pi;

// A pendular scene; `liquid` is the rest of its liquid section (flow style).
scene::LiquidSpec liquid_of(const std::string& liquid) {
  const std::string yaml =
      "name: s\n"
      "domain: {min: [0, 0, 0], max: [4, 4, 4]}\n"
      "particles: {density: 1, list: [[2, 2, 1, 0.5]]}\n"
      "time: {dt: 0.01, steps: 5}\n"
      "liquid: {model: pendular" +
      (liquid.empty() ? std::string() : ", " + liquid) + "}\n";
  return scene::parse_scene(yaml, "s.yaml").liquid;
}

// Willett et al. (2000) Eq. (12)-(13), dimensional, in the paper's half separation.
double willett_eq12(double R, double V, double s, double gamma, double theta) {
  const double half = std::max(s, 0.0) / 2;
  const double S = half * std::sqrt(R / V);
  return 2 * kPi * R * gamma * std::cos(theta) / (1 + 2.1 * S + 10.0 * S * S);
}

// Willett et al. (2000) Eq. (15), dimensional, full separation.
double willett_eq15(double R, double V, double theta) {
  const double v = V / (R * R * R);
  return R * (1 + theta / 2) * (std::cbrt(v) + 0.1 * std::cbrt(v) * std::cbrt(v));
}

double rel(double a, double b) { return std::abs(a / b - 1); }

}  // namespace

// R = 2 R1 R2 / (R1 + R2): for R1 = 1, R2 = 0.5, 2 * 0.5 / 1.5 = 2/3; for equal radii, R.
TEST(BridgeLaw, PairRadiusIsTheHarmonicMean) {
  EXPECT_NEAR(pair_radius(1.0, 0.5), 2.0 / 3.0, 1e-15);
  EXPECT_DOUBLE_EQ(pair_radius(0.7, 0.7), 0.7);
}

// At contact (s = 0) and in overlap (s < 0 counts as contact) Willett's force is its limit
// 2 pi R gamma cos(theta), whatever the volume. Scene: gamma = 0.072, contact_angle 30 degrees
// (the scene key is in degrees), so F = 2 pi R 0.072 sqrt(3)/2.
// Tolerance 1e-14 relative: the law evaluates a product of four factors over 1; only rounding
// (a few ulp, cos(pi/6) against sqrt(3)/2 included) separates it from the hand value.
TEST(BridgeLaw, ForceAtContactIsTwoPiRGammaCosTheta) {
  const BridgeLaw law(liquid_of("surface_tension: 0.072, contact_angle: 30"), nullptr);
  for (double R : {1.0, pair_radius(1.0, 0.5), 1e-3})
    for (double v : {1e-4, 1e-2, 0.05}) {
      const double expected = 2 * kPi * R * 0.072 * std::sqrt(3.0) / 2;
      EXPECT_LT(rel(law.force(v * R * R * R, 0.0, R), expected), 1e-14) << "R " << R << " V/R^3 " << v;
      EXPECT_LT(rel(law.force(v * R * R * R, -0.01 * R, R), expected), 1e-14) << "overlap, R " << R;
    }
}

// One value by hand: R = 1, gamma = 1, theta = 0, V = 0.01, s = 0.05. Half separation 0.025,
// S^ = 0.025 sqrt(1/0.01) = 0.25, 1 + 2.1 * 0.25 + 10 * 0.0625 = 2.15, F = 2 pi / 2.15
// = 2.922411770781203. Tolerance 1e-14 relative (rounding only).
TEST(BridgeLaw, ForceAtAGapByHand) {
  const BridgeLaw law(liquid_of(""), nullptr);  // defaults: gamma = 1, theta = 0
  EXPECT_LT(rel(law.force(0.01, 0.05, 1.0), 2.922411770781203), 1e-14);
}

// Against Eq. (12) coded above, over volumes, gaps up to the rupture distance, contact angles and
// radii (the scale R enters through S = s sqrt(R/V) and the prefactor R gamma). Tolerance 1e-13
// relative: the two expressions are algebraically equal and differ only in the order of their
// roundings (measured: 6.7e-16 at worst); a wrong coefficient (e.g. 1.05 -> 0.5, the chapter's Eq. 4 as
// printed), a missing factor 2 in the separation, or R in place of R^3 in v = V/R^3 fails by
// percents.
TEST(BridgeLaw, ForceMatchesWillettEquation12) {
  for (double theta_deg : {0.0, 20.0, 40.0}) {
    const double theta = theta_deg * kPi / 180;
    const BridgeLaw law(liquid_of("surface_tension: 0.3, contact_angle: " + std::to_string(theta_deg)), nullptr);
    for (double R : {1.0, 0.3, 2.5})
      for (double v : {1e-4, 3e-3, 0.05}) {
        const double V = v * R * R * R, sc = willett_eq15(R, V, theta);
        for (double u : {0.01, 0.1, 0.5, 1.0}) {
          const double s = u * sc;
          EXPECT_LT(rel(law.force(V, s, R), willett_eq12(R, V, s, 0.3, theta)), 1e-13)
              << "theta " << theta_deg << " R " << R << " V/R^3 " << v << " s/s_c " << u;
        }
      }
  }
}

// The rupture distance the code implements is Willett's Eq. (15) (criterion d3, chapter Eq. 5),
// not Lian's leading term. By hand: V = 0.008 R^3 (v^(1/3) = 0.2, v^(2/3) = 0.04):
//   theta = 0:      s_c = R (0.2 + 0.004) = 0.204 R  (R = 1 and R = 2: 0.204, 0.408)
//   theta = 36 deg: s_c = (1 + pi/10) 0.204 R = 0.26808849013323177 R
// and V = 0.01 R^3, theta = 0: 0.22008505783680118 (docs/VALIDATION.md quotes 0.220085).
// Lian's (1 + theta/2) V^(1/3) gives 0.2 at V = 0.008: the code's value is 1 + 0.1 v^(1/3) = 1.02
// times it. Tolerance 1e-14 relative (cube roots and a few products: rounding only).
TEST(BridgeLaw, RuptureDistanceIsWillettEquation15) {
  const BridgeLaw dry_angle(liquid_of(""), nullptr);
  EXPECT_LT(rel(dry_angle.rupture_gap(0.008, 1.0), 0.204), 1e-14);
  EXPECT_LT(rel(dry_angle.rupture_gap(0.008 * 8, 2.0), 0.408), 1e-14);
  EXPECT_LT(rel(dry_angle.rupture_gap(0.01, 1.0), 0.22008505783680118), 1e-14);
  const double lian = std::cbrt(0.008);
  EXPECT_LT(rel(dry_angle.rupture_gap(0.008, 1.0) / lian, 1.02), 1e-14);

  const BridgeLaw wetting(liquid_of("contact_angle: 36"), nullptr);
  EXPECT_LT(rel(wetting.rupture_gap(0.008, 1.0), 0.26808849013323177), 1e-14);
  for (double R : {0.3, 1.0, 2.5})
    for (double v : {1e-5, 1e-3, 0.05}) {
      const double V = v * R * R * R;
      EXPECT_LT(rel(wetting.rupture_gap(V, R), willett_eq15(R, V, 36 * kPi / 180)), 1e-14) << R << " " << v;
    }
}

// Below the threshold volume V_c (liquid.threshold_volume, units of R^3) a bridge exerts no
// force; from V_c on, Willett's. V_c = 1e-3, R = 2: V = 0.9e-3 * 8 gives exactly 0, V = 1.1e-3 * 8
// the contact value 2 pi R = 4 pi (gamma = 1, theta = 0). A bridge without liquid gives 0.
TEST(BridgeLaw, NoForceBelowTheThresholdVolume) {
  const BridgeLaw law(liquid_of("threshold_volume: 1e-3"), nullptr);
  EXPECT_EQ(law.force(0.9e-3 * 8, 0.0, 2.0), 0.0);
  EXPECT_LT(rel(law.force(1.1e-3 * 8, 0.0, 2.0), 4 * kPi), 1e-14);
  EXPECT_EQ(law.force(0.0, 0.0, 2.0), 0.0);
  const BridgeLaw no_threshold(liquid_of(""), nullptr);
  EXPECT_EQ(no_threshold.force(0.0, 0.0, 1.0), 0.0);
}

// V_max: liquid.max_bridge_volume is read in units of R^3 and max_volume(R) = V_max R^3 for the
// pair's harmonic mean radius. Scene value 0.03, R = pair_radius(1, 0.5) = 2/3:
// 0.03 * 8/27 = 0.00888...; the default is 0.057 (R = 1: 0.057; R = 2: 0.456). The scene refuses a
// threshold volume at or above V_max. Tolerance 1e-15 relative (one product).
TEST(BridgeLaw, MaxVolumeIsTheSceneKeyTimesRCubed) {
  const BridgeLaw law(liquid_of("max_bridge_volume: 0.03"), nullptr);
  EXPECT_LT(rel(law.max_volume(pair_radius(1.0, 0.5)), 0.03 * 8.0 / 27.0), 1e-15);
  const BridgeLaw defaults(liquid_of(""), nullptr);
  EXPECT_LT(rel(defaults.max_volume(1.0), 0.057), 1e-15);
  EXPECT_LT(rel(defaults.max_volume(2.0), 0.456), 1e-15);
  EXPECT_THROW(liquid_of("max_bridge_volume: 0.03, threshold_volume: 0.03"), InputError);
}

// ---- the accurate mode (liquid.bridge_force: table) -----------------------------------------

namespace {

std::shared_ptr<const BridgeTable> default_table() {
  const std::string path = std::string(WETCD_SOURCE_DIR) + "/data/bridge_table.h5";
  if (!std::filesystem::exists(path)) return nullptr;
  return std::make_shared<const BridgeTable>(BridgeTable::read(path));
}

}  // namespace

// With the table, force, rupture distance and pressure are the dimensionless Young-Laplace
// solutions scaled by the pair: F = gamma R F*(V/R^3, s/R), s_c = R s_c*(V/R^3), P = gamma/R P*.
// Checked against direct solves of the Young-Laplace equation (young_laplace_bridge,
// young_laplace_rupture_gap) at R = 0.5, gamma = 0.07, theta = 22 deg (between table nodes).
// Tolerances: the table's interpolation error. Measured here: force within 1.3e-3 (bound 5e-3;
// the default table meets 1e-2 over its whole range, BridgeTable.DefaultTableFileMatchesDirectSolves),
// rupture gap within 1.9e-5 (bound 1e-4; interpolated cubic in log V and theta), pressure within
// 3.5e-3 of the contact pressure |P(s = 0)| (bound 1e-2; measured against the contact pressure
// because P changes sign near rupture, where a relative error means nothing). A wrong power of R
// in any of the three scalings is off by a factor 2 or more.
TEST(BridgeLaw, TableModeScalesTheYoungLaplaceSolutions) {
  const auto table = default_table();
  if (!table) GTEST_SKIP() << "data/bridge_table.h5 not generated";
  const BridgeLaw law(liquid_of("bridge_force: table, surface_tension: 0.07, contact_angle: 22"), table);
  const double theta = 22 * kPi / 180, R = 0.5, gamma = 0.07;
  for (double v : {3e-5, 2e-3, 0.04}) {
    const double V = v * R * R * R;
    const double sc = young_laplace_rupture_gap(v, theta);
    EXPECT_LT(rel(law.rupture_gap(V, R), R * sc), 1e-4) << "V/R^3 " << v;
    const double contact_pressure = std::abs(gamma / R * young_laplace_bridge(v, 0.0, theta).pressure);
    for (double u : {0.0, 0.2, 0.6, 0.9, 0.95}) {
      const BridgeShape direct = young_laplace_bridge(v, u * sc, theta);
      ASSERT_TRUE(direct.exists);
      EXPECT_LT(rel(law.force(V, u * sc * R, R), gamma * R * direct.force), 5e-3) << "V/R^3 " << v << " s/s_c " << u;
      EXPECT_LT(std::abs(law.pressure(V, u * sc * R, R) - gamma / R * direct.pressure) / contact_pressure, 1e-2)
          << "V/R^3 " << v << " s/s_c " << u;
    }
  }
}

// Below the table's smallest volume (1e-5 R^3 in the default table) the table mode falls back
// on Willett's closed forms for force and rupture distance (bridge_law.cpp): at V = 4e-6 R^3
// they equal Eq. (12) and (15), to rounding (1e-13 relative, as above).
TEST(BridgeLaw, TableModeBelowTheTableUsesWillett) {
  const auto table = default_table();
  if (!table) GTEST_SKIP() << "data/bridge_table.h5 not generated";
  const BridgeLaw law(liquid_of("bridge_force: table, surface_tension: 0.07, contact_angle: 22"), table);
  const double theta = 22 * kPi / 180, R = 0.5, V = 4e-6 * R * R * R;
  ASSERT_LT(4e-6, table->axes().volume.front());
  const double sc = willett_eq15(R, V, theta);
  EXPECT_LT(rel(law.rupture_gap(V, R), sc), 1e-13);
  for (double u : {0.0, 0.5, 1.0}) EXPECT_LT(rel(law.force(V, u * sc, R), willett_eq12(R, V, u * sc, 0.07, theta)), 1e-13);
}

// A bridge above the table's largest volume has no Laplace pressure: the law refuses it with a
// RuntimeFailure that points at liquid.max_bridge_volume (the cap that keeps bridges inside).
TEST(BridgeLaw, PressureBeyondTheTableNamesMaxBridgeVolume) {
  const auto table = default_table();
  if (!table) GTEST_SKIP() << "data/bridge_table.h5 not generated";
  const BridgeLaw law(liquid_of(""), table);
  const double vmax_table = table->axes().volume.back();
  EXPECT_LT(rel(law.table_volume_limit(2.0), vmax_table * 8), 1e-15);
  try {
    law.pressure(1.5 * vmax_table, 0.0, 1.0);
    ADD_FAILURE() << "no RuntimeFailure beyond the table";
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("liquid.max_bridge_volume"), std::string::npos) << e.what();
  }
}

// A bridge held at the table's largest volume, table_volume_limit(R) = vmax R R R (a funicular
// free bridge capped there), reads back as V / (R R R), one ulp above vmax for R = 1.0619642063190884
// (a grain of input/triaxial_funicular_grains.txt, which stopped the run at its set-up): it is the
// table's end, with the pressure and filling angle of V/R^3 = vmax exactly.
TEST(BridgeLaw, TableLimitReadsBackAsTheTablesEnd) {
  const auto table = default_table();
  if (!table) GTEST_SKIP() << "data/bridge_table.h5 not generated";
  const BridgeLaw law(liquid_of("bridge_force: table, contact_angle: 5"), table);
  const double R = 1.0619642063190884, vmax = table->axes().volume.back();
  const double V = law.table_volume_limit(R);
  ASSERT_GT(V / (R * R * R), vmax);  // the round-off this test is about
  const double exact = vmax * (R * R * R);
  ASSERT_LE(exact / (R * R * R), vmax);
  for (double s : {0.0, 0.01, 0.05}) {
    EXPECT_EQ(law.pressure(V, s, R), law.pressure(exact, s, R)) << "gap " << s;
    EXPECT_EQ(law.filling_angle(V, s, R), law.filling_angle(exact, s, R)) << "gap " << s;
  }
}

// ---- filling angle and the volume at a pressure (always from the table) ---------------------

// The filling angle is the table's at V/R^3 and s/R (an angle: no scale). Below the table's
// smallest volume the law takes the similar bridge of that volume, as for the pressure: the gap
// stretched by sqrt(V_min/V), the angle scaled by (V/V_min)^(1/4), so that psi(k V, sqrt(k) s) =
// k^(1/4) psi(V, s) holds there to rounding. The similarity is rough: against direct solves at
// V = 1e-7 R^3 (theta = 22 deg) psi is 0.84 % too large at contact, 6.4 % at 0.3 of the similar
// bridge's rupture gap (docs/YOUNG_LAPLACE.md).
TEST(BridgeLaw, FillingAngleIsTheTablesAndSimilarBelowIt) {
  const auto table = default_table();
  if (!table) GTEST_SKIP() << "data/bridge_table.h5 not generated";
  const BridgeLaw law(liquid_of("surface_tension: 0.07, contact_angle: 22"), table);
  const double theta = 22 * kPi / 180, R = 0.5, R3 = R * R * R;
  for (double v : {3e-5, 2e-3, 0.04})
    for (double u : {0.0, 0.3, 0.9}) {
      const double s = u * table->rupture_gap(v, theta);
      EXPECT_LT(rel(law.filling_angle(v * R3, s * R, R), table->filling_angle(v, s, theta)), 1e-13);
      EXPECT_LT(rel(law.filling_angle(v * R3, s * R, R), young_laplace_bridge(v, s, theta).filling_angle), 2e-3);
    }
  EXPECT_EQ(law.filling_angle(1e-3 * R3, -0.01, R), law.filling_angle(1e-3 * R3, 0, R));  // contact
  const double vmin = table->axes().volume.front();
  EXPECT_LT(rel(law.filling_angle(vmin * (1 - 1e-12) * R3, 0.001 * R, R), law.filling_angle(vmin * R3, 0.001 * R, R)), 1e-10);
  for (double k : {0.1, 0.01})
    for (double s : {0.0, 1e-3, 3e-3})
      EXPECT_LT(rel(law.filling_angle(k * 0.5 * vmin * R3, std::sqrt(k) * s * R, R), std::pow(k, 0.25) * law.filling_angle(0.5 * vmin * R3, s * R, R)), 1e-13);
  const double v = 1e-7, sc = std::sqrt(v / vmin) * table->rupture_gap(vmin, theta);  // similar bridge's rupture gap
  EXPECT_LT(rel(law.filling_angle(v * R3, 0, R), young_laplace_bridge(v, 0, theta).filling_angle), 0.012);
  EXPECT_LT(rel(law.filling_angle(v * R3, 0.3 * sc * R, R), young_laplace_bridge(v, 0.3 * sc, theta).filling_angle), 0.08);
}

namespace {

double dimensionless(double pressure, double R, double gamma) { return pressure * R / gamma; }

}  // namespace

// volume_at_pressure inverts pressure() at a fixed gap, in the table and below it (the similar
// bridges), at contact (gap <= 0) and at gaps up to past rupture. P -> V -> P at random
// (V from 1e-9 R^3 to the table's largest, s from 0 to 1.1 s_c): measured |P(V')/P - 1| <= 1.3e-15,
// below the table and at contact alike. V -> P -> V gives V back (measured to 1.8e-14) wherever
// the pressure rises with V (dP/dlnV > 0.02 (|P| + sqrt(R/V) gamma/R)) and the bridge spans the
// gap, and a larger volume from the falling side.
TEST(BridgeLaw, VolumeAtPressureInvertsPressure) {
  const auto table = default_table();
  if (!table) GTEST_SKIP() << "data/bridge_table.h5 not generated";
  const double R = 0.5, gamma = 0.07, R3 = R * R * R;
  const BridgeLaw law(liquid_of("bridge_force: table, surface_tension: 0.07, contact_angle: 22"), table);
  const double vmin = table->axes().volume.front(), vmax = table->axes().volume.back();
  std::mt19937_64 random(41);
  std::uniform_real_distribution<double> uniform(0, 1);
  int below_at_contact = 0, below_at_gap = 0, rising = 0;
  double worst = 0, worst_below = 0, worst_contact = 0, worst_volume = 0;
  for (int n = 0; n < 3000; ++n) {
    const double V = 1e-9 * std::pow(vmax / 1e-9, uniform(random)) * R3;
    const double gap = n % 5 == 0 ? -0.01 * uniform(random) : 1.1 * uniform(random) * law.rupture_gap(V, R);
    const double P = law.pressure(V, gap, R);
    const VolumeAtPressure answer = law.volume_at_pressure(P, gap, R);
    ASSERT_NE(answer.outcome, VolumeAtPressure::Outcome::below_table);
    if (!answer.found()) continue;
    const double miss = rel(law.pressure(answer.volume, gap, R), P);
    EXPECT_LT(miss, 1e-13) << V << " " << gap;
    worst = std::max(worst, miss);
    if (gap <= 0) worst_contact = std::max(worst_contact, miss);
    if (answer.volume < vmin * R3) {
      ++(gap <= 0 ? below_at_contact : below_at_gap);
      worst_below = std::max(worst_below, miss);
    }
    const double h = 1e-3, scale = std::abs(dimensionless(P, R, gamma)) + std::sqrt(R3 / V);
    const double slope = dimensionless(law.pressure(std::min(V * (1 + h), vmax * R3), gap, R) - law.pressure(V * (1 - h), gap, R), R, gamma) /
                         std::log(std::min(V * (1 + h), vmax * R3) / (V * (1 - h))) / scale;
    // spanned by the bridge V (1 - h): below the table, the similar bridge's rupture gap
    const double spanned = V * (1 - h) < vmin * R3 ? R * table->rupture_gap(vmin, 22 * kPi / 180) * std::sqrt(V * (1 - h) / (vmin * R3))
                                                   : law.rupture_gap(V * (1 - h), R);
    if (slope > 0.02 && gap <= spanned) {
      ++rising;
      worst_volume = std::max(worst_volume, rel(answer.volume, V));
      EXPECT_NEAR(answer.volume / V, 1, 1e-9) << V << " " << gap;
    }
  }
  std::printf("  pressure back to %.1e (below the table %.1e, at contact %.1e); volume back to %.1e "
              "from the rising side (%d)\n",
              worst, worst_below, worst_contact, worst_volume, rising);
  EXPECT_GT(below_at_contact, 100);
  EXPECT_GT(below_at_gap, 100);
  EXPECT_GT(rising, 800);
}

// What the law says where no bridge at the gap holds the pressure: no_bridge below the least
// pressure at that gap, beyond_table above the largest tabulated volume's (or past its rupture
// gap). At contact every pressure below the table's is held by a similar bridge:
// V = V_min (P(V_min, 0)/P)^2.
TEST(BridgeLaw, VolumeAtPressureOutcomes) {
  const auto table = default_table();
  if (!table) GTEST_SKIP() << "data/bridge_table.h5 not generated";
  using Outcome = VolumeAtPressure::Outcome;
  const double R = 0.5, gamma = 0.07, R3 = R * R * R;
  const BridgeLaw law(liquid_of("surface_tension: 0.07, contact_angle: 22"), table);
  const double vmin = table->axes().volume.front(), vmax = table->axes().volume.back();
  const double contact = law.pressure(vmin * R3, 0, R);
  const VolumeAtPressure small = law.volume_at_pressure(100 * contact, 0, R);
  ASSERT_TRUE(small.found());
  EXPECT_LT(rel(small.volume, vmin * R3 / 1e4), 1e-14);
  EXPECT_EQ(law.volume_at_pressure(0.5 * law.pressure(vmax * R3, 0, R), 0, R).outcome, Outcome::beyond_table);
  // At a gap: scan for the least pressure (at s = 1e-4 R it lies below the table, among the
  // similar bridges).
  for (double s : {0.05 * R, 1e-4 * R}) {
    double least = 0;
    for (int i = 0; i <= 3000; ++i) {
      const double V = 1e-12 * std::pow(vmax / 1e-12, i / 3000.0) * R3;
      if (s <= law.rupture_gap(V, R)) least = std::min(least, law.pressure(V, s, R));
    }
    EXPECT_EQ(law.volume_at_pressure(1.01 * least, s, R).outcome, Outcome::no_bridge) << s;
    EXPECT_TRUE(law.volume_at_pressure(0.99 * least, s, R).found()) << s;
  }
  EXPECT_EQ(law.volume_at_pressure(-1, 1.01 * R * table->rupture_gap(vmax, 22 * kPi / 180), R).outcome,
            Outcome::beyond_table);
  (void)gamma;
}
