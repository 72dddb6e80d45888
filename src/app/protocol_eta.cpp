#include "wetcd/app/protocol_eta.hpp"

#include <cmath>
#include <cstdio>

namespace wetcd {

std::optional<double> steps_to_condition(std::span<const ConditionSample> samples, double target, bool rising,
                                         bool logarithmic) {
  if (samples.empty() || !std::isfinite(target)) return std::nullopt;
  const double last = samples.back().value;
  if (!std::isfinite(last)) return std::nullopt;
  if (rising ? last >= target : last <= target) return 0.0;
  if (samples.size() < 2) return std::nullopt;
  if (logarithmic && !(target > 0)) return std::nullopt;
  auto y = [&](double v) { return logarithmic ? std::log(v) : v; };
  // Least squares of y against the step, centred (the steps are large, their spread small).
  double ms = 0, my = 0;
  for (const ConditionSample& s : samples) {
    if (!std::isfinite(s.step) || !std::isfinite(s.value) || (logarithmic && !(s.value > 0))) return std::nullopt;
    ms += s.step, my += y(s.value);
  }
  const double n = double(samples.size());
  ms /= n, my /= n;
  double sxx = 0, sxy = 0;
  for (const ConditionSample& s : samples) {
    const double dx = s.step - ms;
    sxx += dx * dx, sxy += dx * (y(s.value) - my);
  }
  if (!(sxx > 0)) return std::nullopt;
  const double slope = sxy / sxx;  // per step
  // Towards the target only; a quantity standing still or moving away gives no estimate.
  const double gap = y(target) - y(last);
  if (!(slope != 0) || (gap > 0) != (slope > 0)) return std::nullopt;
  const double steps = gap / slope;
  return std::isfinite(steps) ? std::optional<double>(steps) : std::nullopt;
}

std::optional<double> protocol_steps_left(std::optional<double> present_phase,
                                          std::span<const std::optional<std::uint64_t>> later_phases) {
  if (!present_phase) return std::nullopt;
  double total = *present_phase;
  for (const auto& steps : later_phases) {
    if (!steps) return std::nullopt;
    total += double(*steps);
  }
  return total;
}

std::string format_duration(double seconds) {
  char text[32];
  if (seconds < 120) std::snprintf(text, sizeof text, "~%.0f s", seconds);
  else if (seconds < 120 * 60) std::snprintf(text, sizeof text, "~%.0f min", seconds / 60);
  else std::snprintf(text, sizeof text, "~%.1f h", seconds / 3600);
  return text;
}

}  // namespace wetcd
