#include "wetcd/liquid/bridge_law.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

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
double guarded(F&& lookup) {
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

double BridgeLaw::table_pressure(double v, double g) const {
  const double vmin = table_->axes().volume.front();
  if (!(v <= table_->axes().volume.back()))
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
  return stretch * guarded([&] {
    const double gc = table_->rupture_gap(v, spec_.contact_angle);
    return table_->pressure(v, std::min(g, gc), spec_.contact_angle);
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

}  // namespace wetcd::liquid
