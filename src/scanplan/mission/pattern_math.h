#pragma once

// Arithmetic the flight patterns (survey.h, structure_scan.h) share.

#include <algorithm>
#include <cmath>

namespace scanplan {

// Slack for ceil() of ratios that are integers up to rounding (60 / 10).
inline constexpr double kPatternRatioSlack = 1e-9;

// Number of equal gaps of at most `spacing` (> 0) that span `length`
// (>= 0; 0 gaps for a length of 0).
inline double NumGaps(double length, double spacing) {
  return std::max(0.0, std::ceil(length / spacing - kPatternRatioSlack));
}

}  // namespace scanplan
