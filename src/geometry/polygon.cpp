// Plain double-precision polygon helpers (no CGAL needed here).
#include "archdem/geometry.hpp"

namespace archdem {

double polygon_area(const Polygon& p) {
  // Shoelace formula, summed about the first vertex to limit cancellation for polygons far from the
  // origin.
  const std::size_t n = p.size();
  if (n < 3) return 0.0;
  const double ox = p[0][0], oy = p[0][1];
  double twice = 0.0;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double ax = p[i][0] - ox, ay = p[i][1] - oy;
    const double bx = p[i + 1][0] - ox, by = p[i + 1][1] - oy;
    twice += ax * by - ay * bx;
  }
  return 0.5 * twice;
}

}  // namespace archdem
