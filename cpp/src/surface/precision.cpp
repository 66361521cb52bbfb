#include "velogrow/surface/precision.hpp"

#include <cmath>
#include <string>

#include "velogrow/core/errors.hpp"
#include "velogrow/core/number_text.hpp"

namespace velogrow {

namespace {} // namespace

double max_coordinate_for(double r_min) {
  return r_min * std::ldexp(1.0, 23) / kPrecisionFraction;
}

void require_float_precision(double max_abs, double r_min, const char *what) {
  const double limit = max_coordinate_for(r_min);
  if (max_abs <= limit)
    return;
  // Spacing of float32 values of this magnitude.
  const double spacing = std::ldexp(1.0, std::ilogb(max_abs) - 23);
  throw InvalidInput(std::string(what) + " reaches " + short_number(max_abs) +
                     " from the origin, where float32 positions are " + short_number(spacing) +
                     " apart: too coarse for r_min = " + short_number(r_min) +
                     ". Move it to within " + short_number(limit) +
                     " of the origin (in Blender: set the object's origin to its geometry), or "
                     "raise r_min and r_max together");
}

} // namespace velogrow
