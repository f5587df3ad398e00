#pragma once
// Internal to src/contact: the parts of the contact_lengths stage (detection_stages.hpp), for
// contact_lengths.cpp and the tests. A half-edge is the half of one of a corner's two edges next to
// the corner (side 0: toward the previous ring gridpoint, side 1: toward the next).
#include <utility>
#include <vector>

#include "contact/detection_stages.hpp"

namespace archdem::contact {

using Interval = std::pair<double, double>;

// Frame of A's half-edge from corner P toward its neighbour: origin P, unit tangent, outward normal
// (the ring direction turned -90 degrees), half the edge's length; the outward normal of A's other
// edge at P, whether P is convex, and how deep inside A the band of in-contact faces reaches.
struct HalfEdge {
  double ox, oy, tx, ty, nx, ny, half;
  double wnx = 0, wny = 0;
  bool convex = false;
  double depth = 0;
};

// How deep inside A each candidate's band reaches (index 2 i + side): kCoverOverlap d, or, at a deep
// joint, d beyond the overlap of the half-edge's ends against B: its corner's and its neighbour's
// (B's face over the half-edge lies between the two; at the end of a joint the corner itself may be
// nearer B's side than B's face).
std::vector<double> band_depths(const Model& m, const Ring& ring, const std::vector<Candidate>& found,
                                const DetectionScales& s);

// The frame of candidate f's half-edge `side`, with band depth `depth`.
HalfEdge side_frame(const Model& m, const Ring& ring, const Candidate& f, int side, double depth);

// Takes a half-edge and a straight piece X0 -> X1 (world); appends to `out` the part of the piece that
// lies over [0, half] with its offset from h's line within the band [-depth - tol, band_out], as
// intervals of h's coordinate s. At a convex corner the part inside A's line must also be inside A's
// other edge at the corner: beyond it, a face within the inner band is another joint's, outside A (at
// an acute corner, or a junction whose next joint is within 3 d). That wedge is empty for a flat
// vertex, so the measure stays continuous as a corner's turn passes zero.
void clip_to_band(const HalfEdge& h, double x0, double y0, double x1, double y1, double tol, double band_out,
                  std::vector<Interval>& out);

// Sorts v and replaces it by the union of its non-empty intervals (disjoint, ascending).
void merge_intervals(std::vector<Interval>& v);

// Gives in `out` B's edges (ring positions) that look back at h (outward normals within 60 deg of
// opposite, kFacingCos) and may reach its band. The 60 deg test keeps out the edges of a third block's
// joint at a junction (at a Voronoi junction the neighbouring joints meet at 120 deg).
void edges_looking_back(const Model& m, const Ring& ring, const EdgeGrid& grid, const HalfEdge& h, Index a, Index b,
                        const DetectionScales& s, std::vector<std::pair<Index, Index>>& scratch,
                        std::vector<Index>& out);

// The in-contact part of each candidate's two half-edges, in the half-edge's own coordinate (pieces
// [piece_start[2 i + side], piece_start[2 i + side + 1]), disjoint and ascending), and B's edges that
// look back at each half-edge (facing, likewise by facing_start).
struct InContactPieces {
  std::vector<Index> piece_start;
  std::vector<Interval> pieces;
  std::vector<Index> facing_start;
  std::vector<Index> facing;
};
InContactPieces in_contact_pieces(const Model& m, const Ring& ring, const EdgeGrid& grid,
                                  const std::vector<Candidate>& found, const std::vector<double>& band_depth,
                                  const DetectionScales& s);

// How much of candidate j's half-edges counts as shared with the corners it faces: 1 up to a gap of
// d/2, 0 at d, where its contact is created or deleted (without it a contact created at gap d would
// share its half-edges at once and halve the length of a closed corner facing them: a quarter edge in
// one detection). The gap is that of the physical point: a flat vertex facing a rounded corner of a
// matched pair (a twin) stays apart by up to d' while its twin touches, so the pair's smaller gap
// counts.
double share_weight(const Model& m, const std::vector<Candidate>& found, std::size_t j, const DetectionScales& s);

}  // namespace archdem::contact
