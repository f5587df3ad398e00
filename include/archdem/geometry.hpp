#pragma once
// Plane geometry for the case builder: Voronoi tessellation of the fill and meshing of blocks into
// constant-strain triangles. CGAL is used only behind this header (src/geometry/).
#include <array>
#include <cstdint>
#include <vector>

#include "archdem/model.hpp"

namespace archdem {

using Point2 = std::array<double, 2>;
using Polygon = std::vector<Point2>;  // counter-clockwise, last point not repeated

double polygon_area(const Polygon& p);  // signed, > 0 for counter-clockwise

// Indices of `points` in the order of a Hilbert curve over their bounding square (2^16 x 2^16 cells;
// ties by index): points near each other in space come near each other in the order. The case builder
// numbers Voronoi cells so, so that a cell's gridpoints, zones and contacts sit in memory next to its
// neighbours' (10 to 12 % less CPU time per step on the 5 cm case, measured with archdem-bench).
std::vector<std::size_t> hilbert_order(const std::vector<Point2>& points);

struct VoronoiParams {
  double mean_size = 0.1;          // v_i: mean cell size, m (cells ~ domain area / v_i^2)
  std::uint64_t seed = 1;
  int lloyd_iterations = 0;
  double min_edge_fraction = 0.2;  // edges shorter than this * v_i are merged away
};

struct VoronoiReport {
  std::size_t cells = 0;
  double shortest_edge = 0;   // m, after merging
  double area_sum = 0;        // m^2
};

// Voronoi cells of random seeds, clipped exactly to the (possibly non-convex) domain; densely packed.
// Deterministic for a given seed on any machine.
std::vector<Polygon> voronoi_tessellation(const Polygon& domain, const VoronoiParams& p,
                                          VoronoiReport* report = nullptr);

struct BlockOutline {
  Polygon outline;
  BlockKind kind = BlockKind::Generic;
  Index material = 0;   // zone material
};

struct MeshParams {
  double zone_size = 0.1;      // h: maximum zone edge length, m
  double min_angle_deg = 20.0; // quality bound of the constrained Delaunay mesher
};

struct MeshReport {
  double smallest_zone_area = 0;  // m^2
  double shortest_edge = 0;       // m, shortest boundary edge of any block
  double min_angle_deg = 0;
  double max_edge = 0;
};

// Meshes all blocks in one constrained Delaunay triangulation (so shared edges get the same boundary
// points on both sides), then gives every block its own copy of its gridpoints. Fills m.gp (x, y, x0,
// y0, block; everything else zero/free), m.zones (gp counter-clockwise, material, block, area0) and
// m.blocks (kind, material, counter-clockwise boundary ring, zone list). Global ids = indices.
MeshReport mesh_blocks(const std::vector<BlockOutline>& blocks, const MeshParams& p, Model& m);

}  // namespace archdem
