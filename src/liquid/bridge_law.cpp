#include "wetcd/liquid/bridge_law.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "pressure_inverse.hpp"
#include "wetcd/core/errors.hpp"

namespace wetcd::liquid {

BridgeLaw::BridgeLaw(const scene::LiquidSpec& spec, std::shared_ptr<const BridgeTable> table)
    : spec_(spec), table_(std::move(table)), cos_theta_(std::cos(spec.contact_angle)) {}

double BridgeLaw::willett_force(double volume, double gap, double theta) {
  const double s = std::max(gap, 0.0);
  const double S = s / std::sqrt(volume);  // s sqrt(R/V) with R = 1
  return 2 * std::numbers::pi * std::cos(theta) / (1 + 1.05 * S + 2.5 * S * S);
}

double BridgeLaw::willett_rupture_gap(double volume, double theta) {
  const double c = std::cbrt(volume);
  return (1 + theta / 2) * (c + 0.1 * c * c);
}

namespace {
// A table lookup outside its range is a failure of the run (exit 2 with a checkpoint), not a crash.
template <class F>
auto guarded(F&& lookup) -> decltype(lookup()) {
  try {
    return lookup();
  } catch (const std::out_of_range& e) {
    throw RuntimeFailure(std::string("bridge table: ") + e.what());
  }
}
}  // namespace

double BridgeLaw::rupture_gap(double volume, double radius) const {
  const double v = volume / (radius * radius * radius);
  if (spec_.table_force && v >= table_->axes().volume.front())
    return radius * guarded([&] { return table_->rupture_gap(v, spec_.contact_angle); });
  return radius * willett_rupture_gap(v, spec_.contact_angle);
}

double BridgeLaw::force(double volume, double gap, double radius) const {
  const double r3 = radius * radius * radius;
  const double v = volume / r3;
  if (!(v > 0) || v < spec_.threshold_volume) return 0.0;
  const double g = std::max(gap, 0.0) / radius;
  const double scale = spec_.surface_tension * radius;
  if (spec_.table_force && v >= table_->axes().volume.front()) {
    return scale * guarded([&] {
      const double gc = table_->rupture_gap(v, spec_.contact_angle);
      return table_->force(v, std::min(g, gc), spec_.contact_angle);
    });
  }
  return scale * willett_force(v, g, spec_.contact_angle);
}

BridgeLaw::TablePoint BridgeLaw::table_point(double v, double g) const {
  const double vmin = table_->axes().volume.front(), vmax = table_->axes().volume.back();
  // A bridge held at the table's largest volume (table_volume_limit: vmax R R R) reads back as
  // V / (R R R), which can exceed vmax by an ulp; round-off past the end counts as the end, with
  // the table's own slack (BridgeTable::covers).
  if (v > vmax && v <= vmax * (1 + 1e-12)) v = vmax;
  if (!(v <= vmax))
    throw RuntimeFailure("a liquid bridge holds V/R^3 = " + std::to_string(v) + ", beyond the bridge table (" +
                         std::to_string(table_->axes().volume.back()) + "); lower liquid.max_bridge_volume");
  double stretch = 1;  // small-bridge similarity below the table
  if (v < vmin) {
    stretch = std::sqrt(vmin / v);
    if (!std::isfinite(stretch))  // V below about 1e-308 V_table_min (liquid.min_bridge_volume keeps bridges above)
      throw RuntimeFailure("a liquid bridge holds V/R^3 = " + [&] {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", v);
        return std::string(buf);
      }() + ", too little for the small-bridge similarity of the Laplace pressure (non-finite); raise liquid.min_bridge_volume");
    v = vmin;
    g *= stretch;
  }
  return {v, g, stretch};
}

double BridgeLaw::table_pressure(double v, double g) const {
  const TablePoint point = table_point(v, g);
  return point.stretch * guarded([&] {
    const double gc = table_->rupture_gap(point.volume, spec_.contact_angle);
    return table_->pressure(point.volume, std::min(point.gap, gc), spec_.contact_angle);
  });
}

double BridgeLaw::pressure(double volume, double gap, double radius) const {
  const double v = volume / (radius * radius * radius);
  return spec_.surface_tension / radius * table_pressure(v, std::max(gap, 0.0) / radius);
}

double BridgeLaw::pressure_slope(double volume, double gap, double radius) const {
  const double h = 1e-4;
  return (pressure(volume * (1 + h), gap, radius) - pressure(volume * (1 - h), gap, radius)) / (2 * h * volume);
}

double BridgeLaw::filling_angle(double volume, double gap, double radius) const {
  const TablePoint point = table_point(volume / (radius * radius * radius), std::max(gap, 0.0) / radius);
  // The similar bridge's radial lengths scale with V^(1/4): the filling angle with 1/sqrt(stretch).
  return guarded([&] {
           const double gc = table_->rupture_gap(point.volume, spec_.contact_angle);
           return table_->filling_angle(point.volume, std::min(point.gap, gc), spec_.contact_angle);
         }) /
         std::sqrt(point.stretch);
}

VolumeAtPressure BridgeLaw::volume_at_pressure(double pressure, double gap, double radius) const {
  using Outcome = VolumeAtPressure::Outcome;
  const double r3 = radius * radius * radius;
  const double p = pressure * radius / spec_.surface_tension, g = std::max(gap, 0.0) / radius;
  const double theta = spec_.contact_angle;
  VolumeAtPressure answer = guarded([&] { return table_->volume_at_pressure(p, g, theta); });
  if (answer.outcome != Outcome::below_table) {
    answer.volume *= r3;
    return answer;
  }
  // Below the table: the similar bridges of table_pressure. Over V < V_min at gap g they are the
  // table's bridges of V_min at the gaps g' = g sqrt(V_min / V), with P = sqrt(V_min / V) P(V_min, g').
  const double vmin = table_->axes().volume.front();
  const double vmin_rupture = guarded([&] { return table_->rupture_gap(vmin, theta); });
  if (g == 0) {  // P = sqrt(V_min / V) P(V_min, 0) with P(V_min, 0) < 0, below which p lies
    const double ratio = table_pressure(vmin, 0) / p;
    return {Outcome::found, vmin * ratio * ratio * r3};
  }
  // Samples from V_min down: the volumes at which g' meets the table's gap nodes, then the
  // similar bridge's rupture volume (g' at the rupture gap of V_min).
  const std::vector<double>& nodes = table_->axes().gap;
  const std::size_t first =
      std::size_t(std::upper_bound(nodes.begin(), nodes.end(), g / vmin_rupture) - nodes.begin());
  const std::size_t inner = nodes.size() - 1 > first ? nodes.size() - 1 - first : 0;
  auto similar_volume = [&](double stretched_gap) {
    const double shrink = g / stretched_gap;
    return vmin * shrink * shrink;
  };
  auto sample = [&](std::size_t k) {
    if (k == 0) return vmin;
    if (k <= inner) return similar_volume(nodes[first + k - 1] * vmin_rupture);
    return similar_volume(vmin_rupture);
  };
  detail::SampledRange range;
  range.count = inner + 2;
  range.open_top = false;  // a minimum at V_min: the table's side rises from there (searched above)
  range.open_bottom = false;
  answer = detail::rising_side_volume([&](double v) { return table_pressure(v, g); }, sample, range, p);
  answer.volume *= r3;
  return answer;
}

}  // namespace wetcd::liquid
