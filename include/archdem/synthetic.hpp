#pragma once
// Small structured models built in code, for verification problems and benchmarks (no CGAL needed):
// quadrilateral blocks meshed into nx x ny cells of two constant-strain triangles each.
#include <array>

#include "archdem/case.hpp"

namespace archdem {

// Adds a block whose outline is the quadrilateral p0 p1 p2 p3 (counter-clockwise), bilinearly mapped
// from an nx x ny grid. Returns the block index. Gridpoints get gid = index, zones too.
Index add_quad_block(Model& m, const std::array<std::array<double, 2>, 4>& corners, int nx, int ny,
                     BlockKind kind, Index material);

inline Index add_rect_block(Model& m, double x0, double y0, double x1, double y1, int nx, int ny,
                            BlockKind kind, Index material) {
  return add_quad_block(m, {{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}}, nx, ny, kind, material);
}

// Gridpoints of block b satisfying pred(x, y) (reference positions).
template <class Pred>
std::vector<Index> block_gridpoints(const Model& m, Index b, Pred pred) {
  std::vector<Index> out;
  for (std::size_t i = 0; i < m.gp.size(); ++i)
    if (m.gp.block[i] == b && pred(m.gp.x0[i], m.gp.y0[i])) out.push_back(static_cast<Index>(i));
  return out;
}

// A semicircular arch: n straight-sided voussoirs between radii ri and re (each meshed 2 x 2 cells),
// blocks 0..n-1 from angle 0 to pi, on two springing blocks 0.2 m wider than the ring on each side and
// 0.4 m deep (block n under voussoir 0 at x > 0, block n + 1 under voussoir n - 1), fixed if asked.
// Appends to m (call on an empty model for these block indices).
void add_semicircular_arch(Model& m, double ri, double re, int n, Index material, bool fix_springings);

// Prestwood's masonry (zone material 0: elastic, 2000 kg/m3, 4.14 GPa, nu 0.3) and mortar joints
// (joint material 0, paper Table 1), the latter set as the Mortar interface. Call on an empty model.
void add_masonry_materials(Model& m);

// A running-bond brick wall of nx x ny bricks (each meshed mx x my cells) on a fixed base block:
// the benchmark model of docs/performance.md.
CaseSpec brick_wall_case(int nx, int ny, int mx, int my);

}  // namespace archdem
