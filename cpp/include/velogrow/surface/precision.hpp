#pragma once
// Positions are float32: far from the origin their spacing grows (2^-23 of
// the magnitude), and once it nears r_min, midpoints snap onto endpoints,
// splits stop shortening edges and resampling spawns without bound. The
// engine refuses such a surface up front instead.

namespace velogrow {

/// Float32 spacing may be at most r_min / kPrecisionFraction where the
/// surface lies, i.e. every coordinate within r_min * 2^23 /
/// kPrecisionFraction (32768 r_min) of the origin.
inline constexpr double kPrecisionFraction = 256.0;

/// The largest |coordinate| the positions may have for this r_min.
double max_coordinate_for(double r_min);

/// Throws InvalidInput, naming the farthest coordinate and the spacing there,
/// when `max_abs` (the largest |coordinate| of `what`) exceeds
/// max_coordinate_for(r_min).
void require_float_precision(double max_abs, double r_min, const char *what);

} // namespace velogrow
