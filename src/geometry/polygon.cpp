// Plain double-precision polygon helpers (no CGAL needed here).
#include <algorithm>
#include <utility>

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

std::vector<std::size_t> hilbert_order(const std::vector<Point2>& points) {
  constexpr std::uint32_t kSide = 1u << 16;
  double x0 = 0, y0 = 0, span = 0;
  if (!points.empty()) {
    double x1 = points[0][0], y1 = points[0][1];
    x0 = x1;
    y0 = y1;
    for (const Point2& q : points) {
      x0 = std::min(x0, q[0]);
      y0 = std::min(y0, q[1]);
      x1 = std::max(x1, q[0]);
      y1 = std::max(y1, q[1]);
    }
    span = std::max(x1 - x0, y1 - y0);
  }
  const double to_cell = span > 0 ? (kSide - 1) / span : 0.0;
  std::vector<std::pair<std::uint64_t, std::size_t>> key(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    auto x = static_cast<std::uint32_t>((points[k][0] - x0) * to_cell + 0.5);
    auto y = static_cast<std::uint32_t>((points[k][1] - y0) * to_cell + 0.5);
    x = std::min(x, kSide - 1);
    y = std::min(y, kSide - 1);
    // Distance along the curve: quadrant by quadrant from the top bit, rotating the frame so that each
    // sub-curve starts where the previous one ended.
    std::uint64_t d = 0;
    for (std::uint32_t s = kSide / 2; s > 0; s /= 2) {
      const std::uint32_t rx = (x & s) ? 1 : 0, ry = (y & s) ? 1 : 0;
      d += static_cast<std::uint64_t>(s) * s * ((3 * rx) ^ ry);
      if (ry == 0) {
        if (rx == 1) {
          x = kSide - 1 - x;
          y = kSide - 1 - y;
        }
        std::swap(x, y);
      }
    }
    key[k] = {d, k};
  }
  std::sort(key.begin(), key.end());
  std::vector<std::size_t> order(points.size());
  for (std::size_t k = 0; k < key.size(); ++k) order[k] = key[k].second;
  return order;
}

}  // namespace archdem
