#pragma once
// Internal to src/contact: rounded-boundary geometry of blocks (docs/theory-contacts.md, "Rounding").
// A block boundary is its counter-clockwise ring of gridpoints. Vertex k of block b is ring_gp[
// ring_offset[b] + k]; edge k runs from vertex k to vertex k+1 (mod ring size); its outward normal is
// the edge direction turned -90 degrees.
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>

#include "archdem/contact_detection.hpp"
#include "archdem/model.hpp"

namespace archdem::contact {

// Vertices whose turning angle (180 deg - interior angle) is below this are "flat" and not rounded:
// below 1 deg the arc radius would exceed 115 d', the arc is indistinguishable from the two edges and
// its far-away centre makes corner-corner geometry ill-conditioned.
inline constexpr double kFlatTurn = 1.0 * kPi / 180.0;

// 96 bytes: the per-step searches read these from the rounding cache, and on the 5 cm cases (17 794
// boundary vertices) the cache does not fit in a core's L2, so every byte counts. The outgoing edge's
// unit direction is (-n1y, n1x) wherever it is used (l1 > 0), the incoming edge's length is not used.
struct Vertex {
  double x = 0, y = 0;                              // position
  double n0x = 0, n0y = 0, n1x = 0, n1y = 0;        // outward normals of incoming / outgoing edge
  double l1 = 0;                                    // length of the outgoing edge
  double dt = 0;                                    // tangent distance d' = min(d, l0/2, l1/2)
  double cx = 0, cy = 0, r = 0;                     // arc centre and radius (rounded only)
  bool rounded = false;                             // convex, interior angle < 180 deg - kFlatTurn
};

inline const double kCosFlatTurn = std::cos(kFlatTurn);  // once, not a guarded static per call

// The one test of a vertex's turn against kFlatTurn, from sin and cos of its turning angle theta in
// (-pi, pi] (cross and dot products of the unit directions of its incoming and outgoing edges, or of
// their outward normals: the same): +1 for a convex vertex turning by more than kFlatTurn (rounded),
// -1 for a reflex one (a concave corner of the ring), 0 for a flat vertex, a spike (theta = pi) or a
// zero-length edge. Its users ask different questions of different roundings: whether a vertex is
// rounded now (finish_vertex) or at rest (rounded_at_rest, twin choice), whether a block is convex
// (sharp_reflex); one definition keeps their thresholds one.
inline int sharp_turn(double sin_t, double cos_t) {
  if (!(cos_t < kCosFlatTurn)) return 0;
  return sin_t > 0 ? 1 : sin_t < 0 ? -1 : 0;
}

// A reflex vertex turning by more than kFlatTurn. Blocks without one are convex up to the flat
// vertices, which is what lets a search stop at the current edge (search_feature_first, "settled").
inline bool sharp_reflex(const Vertex& v) {
  return sharp_turn(v.n0x * v.n1y - v.n0y * v.n1x, v.n0x * v.n1x + v.n0y * v.n1y) < 0;
}

// Whether vertex k (local ring index) of block b is rounded in the reference geometry (positions x0,
// y0): the rule of the rounding (sharp_turn of the unit edge directions), a property of the mesh, the
// same on every rank and at every step.
bool rounded_at_rest(const Model& m, Index b, Index k);

// Rounding of vertex k (local ring index) of block b with rounding length d, at current positions.
Vertex vertex_rounding(const Model& m, Index b, Index k, double d);

enum class Feature : std::uint8_t { None = 0, Segment = 1, Arc = 2, Vertex = 3 };

// The closest feature of a block's rounded boundary to a point.
struct Closest {
  Feature kind = Feature::None;
  Index k = -1;                                        // edge (Segment) or vertex (Arc, Vertex)
  double dist = std::numeric_limits<double>::infinity(); // unsigned distance to the feature
  double gap = 0;                                      // signed: > 0 outside the block
  double nx = 0, ny = 0;                               // outward normal of the block there
  double cx = 0, cy = 0, r = 0;                        // arc (Arc only)
};

// Offers edge k of block b (its flat part and its two end vertices: arc if rounded, else the point)
// to `best`, considering only features whose Voronoi region contains (px, py) and whose distance is at
// most max_dist. The choice is by (distance, kind, index), so it does not depend on the order in which
// edges are offered.
void consider_edge(const Model& m, Index b, Index k, double px, double py, double d, double max_dist,
                   Closest& best);

struct Geometry {
  ContactType type = ContactType::CornerEdge;
  Index e0 = -1, e1 = -1;  // gridpoints of block B
  double xi = 0, nx = 0, ny = 0, gap = 0;
  // How the gap was measured: from A's rounded corner's arc, or from the corner point (unrounded, or a
  // rounded corner farther than 2d from B). A rounded corner can switch between the two (by up to d).
  bool corner_rounded = false, from_arc = false;
};

// Contact geometry of the corner at local ring index ka of block a against block b
// (docs/theory-contacts.md, "Contact geometry"): a rounded corner is measured from its arc (the gap
// between A's rounded corner and B's rounded boundary), an unrounded one from the point. B's
// features are searched among its edges `edges` (local ring indices; detection: the edges within
// reach of the corner, edges_within_reach) or, for the tests' reference, in the window of edges
// kb-2 .. kb+2 (the search that update_contact_geometry must reproduce bit for bit). False, and g
// untouched, when no feature's region holds the point searched from.
bool corner_geometry_among(const Model& m, Index a, Index ka, Index b, std::span<const Index> edges, double d,
                           Geometry& g);
bool corner_geometry_window(const Model& m, Index a, Index ka, Index b, Index kb, double d, Geometry& g);

// Closest feature of block b's rounded boundary to the point (px, py) of a contact whose facing edge
// starts at local ring index kb, with roundings at the current positions (max_dist infinite).
// closest_feature_first is the search update_contact_geometry does (the current edge's features
// first, the others only if they could be closer); closest_feature_window is the reference it must
// reproduce bit for bit (the window of edges kb-2 .. kb+2). Both search the whole ring when it has at
// most five edges or no window feature has the point in its region. For the tests.
Closest closest_feature_first(const Model& m, Index b, Index kb, double px, double py, double d);
Closest closest_feature_window(const Model& m, Index b, Index kb, double px, double py, double d);

}  // namespace archdem::contact
