// Pore network benchmark: points per second of the triangulation (CGAL Delaunay with periodic
// images, periodic classes, throat pairing) and of the geometry (volumes, areas, radii, centres,
// lengths), on one core.
//
//   bench_pore_network [N = 100000] [image_shell = 3] [seed = 1]
//
// N random points in a periodic cube at unit number density (mean spacing 1), equal radii 0.5
// (half the spacing: random points overlap, so the geometry also meets closed throats).
// build_pore_network() runs both stages; compute_geometry() is then timed alone on the result,
// and the triangulation time is the difference.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "wetcd/pores/pore_geometry.hpp"
#include "wetcd/pores/triangulation.hpp"

using namespace wetcd;
using namespace wetcd::pores;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 100000;
  const double shell = argc > 2 ? std::atof(argv[2]) : 3.0;
  const unsigned seed = argc > 3 ? unsigned(std::atoi(argv[3])) : 1u;
  const double box = std::cbrt(double(n));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, box);
  std::vector<double> x(n), y(n), z(n), r(n, 0.5);
  for (std::size_t i = 0; i < n; ++i) x[i] = u(rng), y[i] = u(rng), z[i] = u(rng);

  TriangulationInput in;
  in.x = x, in.y = y, in.z = z, in.radius = r;
  in.domain.lo = {0, 0, 0};
  in.domain.hi = {box, box, box};
  in.domain.periodic = {true, true, true};
  in.image_shell = shell;

  const auto t0 = Clock::now();
  PoreNetwork net = build_pore_network(in);
  const auto t1 = Clock::now();
  compute_geometry(net);
  const auto t2 = Clock::now();
  const double total = std::chrono::duration<double>(t1 - t0).count();
  const double geometry = std::chrono::duration<double>(t2 - t1).count();
  const double triangulation = total - geometry;
  std::size_t fallback = 0;
  for (auto f : net.rc_fallback) fallback += f;
  std::printf("N %zu  shell %.2f  cells %zu  faces %zu  vertices %zu  (r_c fallback %zu, closed %zu)\n", n,
              shell, net.cells(), net.faces(), net.vertices(), fallback, net.closed_throats);
  std::printf("build_pore_network %.3f s (triangulation and geometry)\n", total);
  std::printf("triangulation      %.3f s  %.3g points/s\n", triangulation, double(n) / triangulation);
  std::printf("geometry           %.3f s  %.3g points/s\n", geometry, double(n) / geometry);
  return 0;
}
