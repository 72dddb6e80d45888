#pragma once
// The progress line's estimate of the time left to a protocol's end (docs/SCENES.md, Protocols).
// A phase that ends on steps or time has a known number of steps left; one that ends on a
// condition (solid fraction, kinetic energy, axial strain, a wall's position) is extrapolated
// from the rate at which the condition's quantity moved over the recent series rows. Where no
// such rate exists (too few rows, the quantity standing still or moving away from its target),
// there is no estimate, and the line says nothing rather than a wrong number.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace wetcd {

// One series row of the quantity a phase's end condition watches.
struct ConditionSample {
  double step = 0;
  double value = 0;
};

// Steps left until `value` reaches `target` (rising: value >= target ends the phase; else
// value <= target), from the least-squares rate d value / d step over the samples (ascending
// steps, at least two distinct). logarithmic: the rate of log(value) (a decaying kinetic energy
// falls about exponentially; every value and the target must then be > 0). 0 when the last
// sample has reached the target; nullopt when no estimate exists.
std::optional<double> steps_to_condition(std::span<const ConditionSample> samples, double target, bool rising,
                                         bool logarithmic);

// The protocol's steps left: those of the present phase (known, or estimated, or nullopt) plus
// those of every later phase (known for steps and time; nullopt for a condition, which makes the
// sum unknown).
std::optional<double> protocol_steps_left(std::optional<double> present_phase,
                                          std::span<const std::optional<std::uint64_t>> later_phases);

// "~45 s", "~12 min", "~3.4 h" (seconds: >= 0, finite).
std::string format_duration(double seconds);

}  // namespace wetcd
