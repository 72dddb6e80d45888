// Tests of the funicular liquid bodies (src/liquid/funicular/funicular_liquid.cpp, docs/FUNICULAR.md)
// on hand-built packings: the cluster volume of Eq. 6-7 against an independent quadrature, and
// each criterion fired on one side of a threshold known from the geometry and not on the other.
// Measured deviations are quoted beside the tolerances.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <vector>

#include "wetcd/core/errors.hpp"
#include "wetcd/liquid/bridge_law.hpp"
#include "wetcd/liquid/bridge_table.hpp"
#include "wetcd/liquid/funicular/funicular_liquid.hpp"
#include "wetcd/liquid/young_laplace.hpp"
#include "wetcd/pores/meniscus.hpp"
#include "wetcd/pores/triangulation.hpp"
#include "funicular_fixtures.hpp"

using namespace wetcd;
using funicular::FunicularLiquid;

using namespace wetcd::test_funicular;

// i1 with the half-angle reading: bridges at 30 deg +- 0.2 deg filling angle on each contact of
// three touching grains (the throat's angle at every grain is 60 deg). The volumes are the
// Young-Laplace solver's (the table's filling angle is within 7.5e-4 relative of it, 0.02 deg).
TEST(FunicularCriteria, TrimerFormsWhereTheFillingAnglesReachTheThroatAngle) {
  const Packing p = trimer(30);
  for (double psi_deg : {29.8, 30.2}) {
    const double psi = psi_deg * kPi / 180;
    const double v = liquid::young_laplace_bridge_at_filling_angle(psi, 0, kTheta).volume;
    auto L = p.liquid();
    L->add_bridge(p.site(0, 1), v);
    L->add_bridge(p.site(0, 2), v);
    L->add_bridge(p.site(1, 2), v);
    const double before = L->liquid_volume();
    L->relax();
    const auto clusters = L->clusters();
    EXPECT_EQ(clusters.size(), psi_deg > 30 ? 1u : 0u) << psi_deg;
    if (!clusters.empty()) {
      EXPECT_EQ(clusters[0].morphology, funicular::Morphology::Trimer);
      EXPECT_EQ(clusters[0].throats, 1u);
      EXPECT_EQ(clusters[0].menisci, 2u);
      EXPECT_EQ(clusters[0].bridges, 3u);
    }
    EXPECT_NEAR(L->liquid_volume(), before, 1e-15 * before);
  }
}

// Eq. 6-7 for the trimer: two menisci (cylinder volumes by a quadrature over the disc of the
// sphere's height above the throat plane) and (1 + 2 epsilon) of its three bridges, each the
// Young-Laplace bridge at the cluster's pressure (solver, not table).
TEST(FunicularVolume, TrimerVolumeMatchesQuadratureAndYoungLaplace) {
  const Packing p = trimer(30);
  auto L = p.liquid();
  const double v = liquid::toroidal_bridge_at_filling_angle(31 * kPi / 180, 0, kTheta).volume;
  for (auto [i, j] : {std::pair{0u, 1u}, {0u, 2u}, {1u, 2u}}) L->add_bridge(p.site(i, j), v);
  L->relax();
  ASSERT_EQ(L->clusters().size(), 1u);
  for (double r : {0.3, 0.45, 0.7}) {
    // the menisci: throat of the three grains, gas above and below
    double cylinders = 0;
    for (double side : {1.0, -1.0}) {
      pores::Throat t;
      for (int k = 0; k < 3; ++k) t.p[k] = p.x[k], t.R[k] = 1;
      t.normal_into_gas = {0, 0, side};
      const pores::Meniscus m = pores::place_meniscus(t, r, kTheta);
      ASSERT_TRUE(m.exists);
      // quadrature over the disc of radius a about T: height of the sphere's lower surface
      const int n = 400;
      double sum = 0;
      for (int k = 0; k < n; ++k) {
        const double rho = (k + 0.5) * m.cylinder_radius / n;
        sum += 2 * kPi * rho * (m.height_centre - std::sqrt(r * r - rho * rho)) * m.cylinder_radius / n;
      }
      cylinders += sum;
    }
    // the bridges at P = -2 gamma / r: bisection on the Young-Laplace volume
    const double P = -2 / r;
    double lo = 1e-6, hi = 0.1;
    for (int it = 0; it < 60; ++it) {
      const double mid = std::sqrt(lo * hi);
      (liquid::young_laplace_bridge(mid, 0, kTheta).pressure < P ? lo : hi) = mid;
    }
    const double vb = std::sqrt(lo * hi);
    const double expected = cylinders + (1 + 2 * 0.07) * 3 * vb;
    const double got = L->cluster_volume_at_radius(0, r);
    // The table's pressure is within 5e-3 of the solver's (docs/YOUNG_LAPLACE.md), which moves the
    // bridge volume by about as much; measured -7.2e-4, -4.1e-4, -9.0e-4 at r = 0.3, 0.45, 0.7.
    EXPECT_NEAR(got, expected, 5e-3 * expected) << "r = " << r;
  }
}

// d3: a free bridge across a gap holds just above or just below the smallest volume that spans it.
TEST(FunicularCriteria, BridgeRupturesBelowTheVolumeThatSpansItsGap) {
  const Packing p = trimer(33);  // grains 1 and 2 apart
  const double gap = p.gap(1, 2);
  const double vc = [&] {  // rupture_gap(V) = gap, by bisection on the law (the d3 of Eq. 5)
    double lo = 1e-6, hi = 0.1;
    for (int it = 0; it < 100; ++it) {
      const double mid = std::sqrt(lo * hi);
      (table_law()->rupture_gap(mid, 1) < gap ? lo : hi) = mid;
    }
    return hi;
  }();
  for (double f : {0.999, 1.001}) {
    auto L = p.liquid();
    L->add_bridge(p.site(1, 2), f * vc);
    if (f < 1) {
      EXPECT_THROW(L->relax(), InputError);  // a set-up bridge that cannot exist is refused
      continue;
    }
    L->relax();
    EXPECT_EQ(L->bridge_alive()[0], 1);
  }
}

// d1: the trimer drains when its menisci's axis height falls below lambda R. The threshold radius
// r* comes from the meniscus geometry (bisection on H(r) = lambda R); the trimer is placed at
// r* (1 +- 1e-6).
TEST(FunicularCriteria, TrimerDrainsBelowTheThinMeniscusHeight) {
  const Packing p = trimer(30);
  pores::Throat t;
  for (int k = 0; k < 3; ++k) t.p[k] = p.x[k], t.R[k] = 1;
  t.normal_into_gas = {0, 0, 1};
  double lo = pores::entry_radius(t, kTheta) * (1 + 1e-9), hi = 2;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (pores::place_meniscus(t, mid, kTheta).height_axis < 0.15 ? lo : hi) = mid;
  }
  const double r_star = hi;
  for (double f : {1 - 1e-6, 1 + 1e-6}) {
    auto L = p.liquid();
    const double v = liquid::toroidal_bridge_at_filling_angle(31 * kPi / 180, 0, kTheta).volume;
    for (auto [i, j] : {std::pair{0u, 1u}, {0u, 2u}, {1u, 2u}}) L->add_bridge(p.site(i, j), v);
    L->relax();
    ASSERT_EQ(L->clusters().size(), 1u);
    // the trimer at radius f r*, with the volume Eq. 6-7 gives there
    const double vt = L->cluster_volume_at_radius(0, f * r_star);
    std::vector<std::int32_t> faces = L->face_cluster(), cells = L->cell_cluster();
    L->restore(L->bridge_volume(), L->bridge_alive(), faces, cells, L->cell_gas(), {vt}, {f * r_star}, 0, "test");
    const double before = L->liquid_volume();
    L->relax();
    EXPECT_EQ(L->clusters().size(), f < 1 ? 0u : 1u) << f;
    EXPECT_NEAR(L->liquid_volume(), before, 1e-14 * before);
    if (f < 1) {  // three bridges at one pressure share the trimer's liquid
      const auto& vb = L->bridge_volume();
      EXPECT_NEAR(vb[0], vb[1], 1e-12 * vb[0]);
    }
  }
}

// i4: in a regular cell of four touching grains the meniscus of one face reaches the fourth grain
// when its centre reaches the cell centre: r = -R c + sqrt(R^2 c^2 - R^2 + R_cell^2) (docs/MENISCI.md,
// M11). A trimer on that face, placed just below and just above, with liquid enough to fill the
// pore.
TEST(FunicularCriteria, PoreFillsWhereTheMeniscusReachesTheFourthGrain) {
  const double s = 2 / std::sqrt(8.0);
  Packing p{{{s, s, s}, {s, -s, -s}, {-s, s, -s}, {-s, -s, s}, {-2.5, -2.5, -2.5}}, {1, 1, 1, 1, 0.1}};
  const double R_cell = 2 * std::sqrt(6.0) / 4, c = std::cos(kTheta);
  const double r_i4 = -c + std::sqrt(c * c - 1 + R_cell * R_cell);
  for (double f : {1 - 1e-6, 1 + 1e-6}) {
    auto L = p.liquid();
    const double v = 0.02;  // on the face only: no bridge to grain 0 that i2 could take first
    for (auto [i, j] : {std::pair{1u, 2u}, {1u, 3u}, {2u, 3u}}) L->add_bridge(p.site(i, j), v);
    L->relax();  // bridges only: too small for trimers
    ASSERT_EQ(L->clusters().size(), 0u);
    // wet the face (1, 2, 3) opposite grain 0 as a trimer with its meniscus into the regular cell
    const pores::PoreNetwork& net = L->network();
    std::int64_t face = -1, cell = -1;
    for (std::size_t q = 0; q < net.cells(); ++q) {
      bool regular = true;
      for (int k = 0; k < 4; ++k) regular = regular && net.vertex_grain[net.cell_vertex[q][k]] < 4;
      if (regular) cell = std::int64_t(q);
    }
    ASSERT_GE(cell, 0);
    for (int k = 0; k < 4; ++k)
      if (net.vertex_grain[net.cell_vertex[cell][k]] == 0) face = net.cell_face[cell][k];
    ASSERT_GE(face, 0);
    std::vector<std::int32_t> faces(net.faces(), -1), cells(net.cells(), -1);
    faces[face] = 0;
    // volume: enough for the filled pore and its menisci, so that the fill is not refused
    L->restore(L->bridge_volume(), L->bridge_alive(), faces, cells, L->cell_gas(), {net.pore_volume[cell] + 0.1},
               {f * r_i4}, 0, "test");
    ASSERT_EQ(L->clusters().size(), 1u);
    const double before = L->liquid_volume();
    L->relax();
    const auto cl = L->clusters();
    std::uint32_t filled = 0;
    for (const auto& k : cl) filled += k.pores;
    EXPECT_EQ(filled, f < 1 ? 0u : 1u) << f;
    EXPECT_NEAR(L->liquid_volume(), before, 1e-14 * before);
  }
}

// d2: a filled pore whose cluster holds less liquid than its menisci need at their entry radius
// drains; with a little more it stays. (One closing grain: the pore has menisci on three faces,
// so that draining it cannot trap a bubble, i3's exception with four.)
TEST(FunicularCriteria, FilledPoreDrainsWhenTheLiquidCannotHoldItsMenisci) {
  const double s = 2 / std::sqrt(8.0);
  Packing p{{{s, s, s}, {s, -s, -s}, {-s, s, -s}, {-s, -s, s}, {-2.5, -2.5, -2.5}}, {1, 1, 1, 1, 0.1}};
  auto probe = p.liquid();
  const pores::PoreNetwork& net = probe->network();
  std::int64_t cell = -1;
  for (std::size_t q = 0; q < net.cells(); ++q) {
    bool regular = true;
    for (int k = 0; k < 4; ++k) regular = regular && net.vertex_grain[net.cell_vertex[q][k]] < 4;
    if (regular) cell = std::int64_t(q);
  }
  ASSERT_GE(cell, 0);
  std::vector<std::int32_t> faces(net.faces(), -1), cells(net.cells(), -1);
  cells[cell] = 0;
  for (int k = 0; k < 4; ++k) faces[net.cell_face[cell][k]] = 0;
  // the entry radius of the regular throats (equal radii: rho - R cos theta ... M7) and the volume
  // of the filled pore with its four menisci there
  pores::Throat t;
  for (int k = 0; k < 3; ++k) t.p[k] = p.x[k + 1], t.R[k] = 1;
  t.normal_into_gas = (-1.0) * p.x[0];
  const double entry = pores::entry_radius(t, kTheta);
  EXPECT_NEAR(entry, -std::cos(kTheta) + std::sqrt(4.0 / 3.0 - std::pow(std::sin(kTheta), 2)), 1e-12);
  probe->restore({}, {}, faces, cells, probe->cell_gas(), {1.0}, {2 * entry}, 0, "test");
  const double v_entry = probe->cluster_volume_at_radius(0, entry * (1 + 1e-12));
  for (double f : {1 - 1e-6, 1 + 1e-6}) {
    auto L = p.liquid();
    L->restore({}, {}, faces, cells, L->cell_gas(), {f * v_entry}, {2 * entry}, 0, "test");
    L->condense(0.0);  // (no liquid: only re-solves the pressure from the volume)
    const double before = L->liquid_volume();
    L->relax();
    // (What the drained pore's liquid does next depends on this closed little packing; the
    // criterion itself is what is tested.)
    EXPECT_EQ(L->report().fired[funicular::kD2], f < 1 ? 1u : 0u) << f;
    if (f > 1) {
      EXPECT_EQ(L->clusters().at(0).pores, 1u);
    }
    EXPECT_NEAR(L->liquid_volume(), before, 1e-14 * before);
  }
}

namespace {

// The regular cell of four touching grains of radius 1 and a small closing grain (as in the i4
// and d2 tests): the network's regular cell and its face opposite each grain.
struct RegularCell {
  Packing p;
  std::int64_t cell = -1;
  std::array<std::int64_t, 4> face_opposite{-1, -1, -1, -1};
};

RegularCell regular_cell() {
  const double s = 2 / std::sqrt(8.0);
  RegularCell rc{Packing{{{s, s, s}, {s, -s, -s}, {-s, s, -s}, {-s, -s, s}, {-2.5, -2.5, -2.5}}, {1, 1, 1, 1, 0.1}}};
  const pores::PoreNetwork net = rc.p.network();
  for (std::size_t q = 0; q < net.cells(); ++q) {
    bool regular = true;
    for (int k = 0; k < 4; ++k) regular = regular && net.vertex_grain[net.cell_vertex[q][k]] < 4;
    if (regular) rc.cell = std::int64_t(q);
  }
  if (rc.cell >= 0)
    for (int k = 0; k < 4; ++k) rc.face_opposite[net.vertex_grain[net.cell_vertex[rc.cell][k]]] = net.cell_face[rc.cell][k];
  return rc;
}

// The throat of the regular cell's face opposite grain `l`, seen from the cell (gas side).
pores::Throat cell_throat(const Packing& p, std::uint32_t l) {
  pores::Throat t;
  int k = 0;
  for (std::uint32_t g = 0; g < 4; ++g)
    if (g != l) t.p[k] = p.x[g], t.R[k] = 1, ++k;
  t.normal_into_gas = p.x[l] - (1.0 / 3.0) * (t.p[0] + t.p[1] + t.p[2]);
  return t;
}

}  // namespace

// i3: the pentamer of the two faces (1, 2, 3) and (0, 1, 2) of the regular cell, both menisci
// into the cell. They touch inside it (Eq. M10) from a radius found on the meniscus geometry
// alone (bisection of pores::imbibition_i3_menisci_touch, tested on its own in test_meniscus.cpp).
// That radius (0.2645) lies above the one where a meniscus reaches the opposite grain (i4, M11:
// 0.2255), so the pentamer placed just below it fills the pore by i4, and just above by i3
// (tested first): i3 fires on one side of its threshold and not on the other.
TEST(FunicularCriteria, PoreFillsWhereTwoMenisciTouchInIt) {
  const RegularCell rc = regular_cell();
  ASSERT_GE(rc.cell, 0);
  const pores::Throat t1 = cell_throat(rc.p, 0), t2 = cell_throat(rc.p, 3);
  pores::PoreBody body;
  for (int q = 0; q < 4; ++q) body.p[q] = rc.p.x[q], body.R[q] = 1;
  auto touch = [&](double r) {
    const pores::Meniscus a = pores::place_meniscus(t1, r, kTheta), b = pores::place_meniscus(t2, r, kTheta);
    return a.exists && b.exists && pores::imbibition_i3_menisci_touch(body, a, b);
  };
  double lo = pores::entry_radius(t1, kTheta) * (1 + 1e-9), hi = 0.28;  // (touching from 0.2645 to at least 0.298)
  ASSERT_FALSE(touch(lo));
  ASSERT_TRUE(touch(hi));
  for (int it = 0; it < 200 && hi - lo > 1e-13 * hi; ++it) (touch(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
  const double r_i3 = hi;  // measured 0.26447
  const double c = std::cos(kTheta), r_i4 = -c + std::sqrt(c * c - 1 + 1.5);  // M11, R_cell = sqrt(6) / 2
  ASSERT_GT(r_i3, r_i4 * (1 + 1e-3));
  for (double f : {1 - 1e-6, 1 + 1e-6}) {
    auto L = rc.p.liquid();
    const double v = 0.02;  // too small for i1 (psi_ij + psi_ik < 60 deg), as in the i4 test
    for (auto [i, j] : {std::pair{0u, 1u}, {0u, 2u}, {1u, 2u}, {1u, 3u}, {2u, 3u}}) L->add_bridge(rc.p.site(i, j), v);
    L->relax();
    ASSERT_EQ(L->clusters().size(), 0u);
    const pores::PoreNetwork& net = L->network();
    std::vector<std::int32_t> faces(net.faces(), -1), cells(net.cells(), -1);
    faces[rc.face_opposite[0]] = 0, faces[rc.face_opposite[3]] = 0;  // one cluster: they share the bridge 1-2
    // enough liquid for the filled pore and its menisci, so that the fill is not refused
    L->restore(L->bridge_volume(), L->bridge_alive(), faces, cells, L->cell_gas(), {net.pore_volume[rc.cell] + 0.1},
               {f * r_i3}, 0, "test");
    ASSERT_EQ(L->clusters().size(), 1u);
    ASSERT_EQ(L->clusters()[0].morphology, funicular::Morphology::Pentamer);
    const double before = L->liquid_volume();
    L->relax();
    // Below r_i3 the menisci are already past r_i4: the pore fills by i4 instead.
    EXPECT_EQ(L->report().fired[funicular::kI3], f < 1 ? 0u : 1u) << f;
    EXPECT_EQ(L->report().fired[funicular::kI4], f < 1 ? 1u : 0u) << f;
    std::uint32_t filled = 0;
    for (const auto& k : L->clusters()) filled += k.pores;
    EXPECT_GE(filled, 1u) << f;
    EXPECT_NEAR(L->liquid_volume(), before, 1e-14 * before);
  }
}

// i2 (Melrose): the trimer on the face (1, 2, 3) of the regular cell, its meniscus into the cell,
// and a free bridge 0-1 to the fourth grain, of filling angle psi_b = 25 deg (beta = 2 psi_b).
// The meniscus fires i2 at grain 1 where psi_m(r) + beta / 2 > phi(r) (Sec. 3.3.2); the threshold
// radius r_i2 from the criterion function alone (bisection of pores::imbibition_i2_melrose). The
// bridge is small enough that i1 leaves the dry faces (0, 1, 2) and (0, 1, 3) alone (psi_01 +
// psi_12 < 60 deg at r_i2, asserted). In the regular cell r_i2 lies above i4's radius (M11), as
// r_i3 does in the i3 test: the trimer placed just above r_i2 fills the pore by i2 (tested
// before i4), just below by i4, and i2 does not fire there.
TEST(FunicularCriteria, PoreFillsWhereTheMeniscusMeetsABridgeToTheFourthGrain) {
  const RegularCell rc = regular_cell();
  ASSERT_GE(rc.cell, 0);
  const pores::Throat t = cell_throat(rc.p, 0);  // corners: grains 1, 2, 3
  const double psi_b = 25 * kPi / 180;
  const double vb = liquid::young_laplace_bridge_at_filling_angle(psi_b, 0, kTheta).volume;
  const double beta = 2 * table_law()->filling_angle(vb, 0, 1);  // what the model reads for the bridge
  ASSERT_NEAR(beta, 2 * psi_b, 1e-2);
  auto fires = [&](double r) {
    const pores::Meniscus m = pores::place_meniscus(t, r, kTheta);
    return m.exists && pores::imbibition_i2_melrose(t, m, 0, rc.p.x[0], beta).fires;
  };
  double lo = pores::entry_radius(t, kTheta) * (1 + 1e-9), hi = 0.6;
  ASSERT_FALSE(fires(lo));
  ASSERT_TRUE(fires(hi));
  for (int it = 0; it < 200 && hi - lo > 1e-13 * hi; ++it) (fires(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
  const double r_i2 = hi;
  const double c = std::cos(kTheta), r_i4 = -c + std::sqrt(c * c - 1 + 1.5);  // M11, R_cell = sqrt(6) / 2
  ASSERT_GT(r_i2, r_i4 * (1 + 1e-3));  // measured 0.34846 against 0.22545
  for (double f : {1 - 1e-6, 1 + 1e-6}) {
    auto L = rc.p.liquid();
    const double v = 0.02;  // the trimer's bridges (as in the i4 test)
    L->add_bridge(rc.p.site(0, 1), vb);
    for (auto [i, j] : {std::pair{1u, 2u}, {1u, 3u}, {2u, 3u}}) L->add_bridge(rc.p.site(i, j), v);
    L->relax();
    ASSERT_EQ(L->clusters().size(), 0u);
    const pores::PoreNetwork& net = L->network();
    std::vector<std::int32_t> faces(net.faces(), -1), cells(net.cells(), -1);
    faces[rc.face_opposite[0]] = 0;
    L->restore(L->bridge_volume(), L->bridge_alive(), faces, cells, L->cell_gas(), {net.pore_volume[rc.cell] + 0.1},
               {f * r_i2}, 0, "test");
    ASSERT_EQ(L->clusters().size(), 1u);
    ASSERT_EQ(L->clusters()[0].morphology, funicular::Morphology::Trimer);
    // i1 cannot take the dry face (0, 1, 2) first: psi_01 + psi_12 < 60 deg at the volumes the
    // criteria read (the restored ones)
    const double psi_sum = table_law()->filling_angle(L->bridge_volume()[0], 0, 1) +
                           table_law()->filling_angle(L->bridge_volume()[1], 0, 1);
    ASSERT_LT(psi_sum, kPi / 3);
    const double before = L->liquid_volume();
    L->relax();
    EXPECT_EQ(L->report().fired[funicular::kI1], 0u) << f;
    EXPECT_EQ(L->report().fired[funicular::kI2], f < 1 ? 0u : 1u) << f;
    EXPECT_EQ(L->report().fired[funicular::kI4], f < 1 ? 1u : 0u) << f;  // below r_i2 (above r_i4): i4
    std::uint32_t filled = 0;
    for (const auto& k : L->clusters()) filled += k.pores;
    EXPECT_GE(filled, 1u) << f;
    EXPECT_NEAR(L->liquid_volume(), before, 1e-14 * before);
  }
}

// i2 where it fires before i4: the fourth grain of the cell smaller (R0 = 0.5, touching the three
// unit grains), so that its bridge to grain 1 (filling angle 28 deg in the law's reading) reaches
// the meniscus below the radius where the meniscus touches the grain (r_i2 = 0.1830, r_i4 =
// 0.1867, each by bisection of its criterion function on the geometry), with trimer bridges small
// enough that i1 cannot take the dry face (0, 1, 2) (asserted). Just below r_i2 nothing fills the
// pore; just above i2 does.
TEST(FunicularCriteria, PoreFillsByMelroseBeforeTheMeniscusReachesASmallFourthGrain) {
  const double s = 2 / std::sqrt(8.0), R0 = 0.5;
  const Vec3 p1{s, -s, -s}, p2{-s, s, -s}, p3{-s, -s, s}, C = (1.0 / 3.0) * (p1 + p2 + p3);
  const Vec3 up = (-1 / norm(C)) * C;
  const Vec3 p0 = C + std::sqrt((1 + R0) * (1 + R0) - 4.0 / 3.0) * up;
  const Packing p{{p0, p1, p2, p3, {-2.5, -2.5, -2.5}}, {R0, 1, 1, 1, 0.1}};
  ASSERT_NEAR(p.gap(0, 1), 0, 1e-12);
  const pores::PoreNetwork net0 = p.network();
  std::int64_t cell = -1, face = -1;
  for (std::size_t q = 0; q < net0.cells(); ++q) {
    bool inner = true;
    for (int k = 0; k < 4; ++k) inner = inner && net0.vertex_grain[net0.cell_vertex[q][k]] < 4;
    if (inner) cell = std::int64_t(q);
  }
  ASSERT_GE(cell, 0);
  for (int k = 0; k < 4; ++k)
    if (net0.vertex_grain[net0.cell_vertex[cell][k]] == 0) face = net0.cell_face[cell][k];
  ASSERT_GE(face, 0);
  pores::Throat t;
  t.p[0] = p1, t.p[1] = p2, t.p[2] = p3, t.R[0] = t.R[1] = t.R[2] = 1;
  t.normal_into_gas = p0 - C;
  const double rb = p.site(0, 1).radius;
  const double vb = liquid::young_laplace_bridge_at_filling_angle(28 * kPi / 180, 0, kTheta).volume * rb * rb * rb;
  const double beta = 2 * table_law()->filling_angle(vb, 0, rb);  // what the model reads
  auto bisect = [&](auto&& fires) {
    double lo = pores::entry_radius(t, kTheta) * (1 + 1e-9), hi = 1;
    EXPECT_FALSE(fires(lo));
    EXPECT_TRUE(fires(hi));
    for (int it = 0; it < 200 && hi - lo > 1e-13 * hi; ++it) (fires(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
    return hi;
  };
  const double r_i2 = bisect([&](double r) {
    const pores::Meniscus m = pores::place_meniscus(t, r, kTheta);
    return m.exists && pores::imbibition_i2_melrose(t, m, 0, p0, beta).fires;
  });
  const double r_i4 = bisect([&](double r) {
    const pores::Meniscus m = pores::place_meniscus(t, r, kTheta);
    return m.exists && pores::imbibition_i4_grain_touch(m, p0, R0, kTheta).fires;
  });
  ASSERT_LT(r_i2, r_i4 * (1 - 1e-3));  // measured 0.18300 against 0.18671
  // (r_i2 lies close to the entry radius 0.1552, where the meniscus is thinner than 0.15 R: d1 would
  // drain the throat below r_i2 and the liquid re-form; a smaller lambda keeps the trimer.)
  funicular::Parameters par = parameters();
  par.drainage_lambda = 0.01;
  for (double f : {1 - 1e-6, 1 + 1e-6}) {
    auto L = p.liquid(par);
    const double v = 0.005;  // the trimer's bridges: small, so that i1 leaves the face (0, 1, 2) dry
    L->add_bridge(p.site(0, 1), vb);
    for (auto [i, j] : {std::pair{1u, 2u}, {1u, 3u}, {2u, 3u}}) L->add_bridge(p.site(i, j), v);
    L->relax();
    ASSERT_EQ(L->clusters().size(), 0u);
    const pores::PoreNetwork& net = L->network();
    std::vector<std::int32_t> faces(net.faces(), -1), cells(net.cells(), -1);
    faces[face] = 0;
    L->restore(L->bridge_volume(), L->bridge_alive(), faces, cells, L->cell_gas(), {net.pore_volume[cell] + 0.1},
               {f * r_i2}, 0, "test");
    ASSERT_EQ(L->clusters().size(), 1u);
    const double angle012 = std::acos(dot(p0 - p1, p2 - p1) / (norm(p0 - p1) * norm(p2 - p1)));
    ASSERT_LT(table_law()->filling_angle(L->bridge_volume()[0], 0, rb) + table_law()->filling_angle(L->bridge_volume()[1], 0, 1),
              angle012);
    const double before = L->liquid_volume();
    L->relax();
    EXPECT_EQ(L->report().fired[funicular::kI1], 0u) << f;
    EXPECT_EQ(L->report().fired[funicular::kI2], f < 1 ? 0u : 1u) << f;
    EXPECT_EQ(L->report().fired[funicular::kI4], 0u) << f;
    std::uint32_t filled = 0;
    for (const auto& k : L->clusters()) filled += k.pores;
    EXPECT_EQ(filled, f < 1 ? 0u : 1u) << f;
    EXPECT_NEAR(L->liquid_volume(), before, 1e-14 * before);
  }
}
