#pragma once
// Internal to src/contact: the stages of contact detection, in the order detect_contacts_with_cell
// (contact_detection.cpp) runs them, with the data passed between them. Method and parameters:
// docs/theory-contacts.md.
//   index_rings -> build_edge_grid -> query_deepening (history) -> find_candidates -> contact_lengths ->
//   merge_twins (history) -> build_contact_list (history carry-over)
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "contact/contact_geometry.hpp"

namespace archdem::contact {

// detect_contacts with a given bin (cell) size, m; <= 0 picks the default. A cell size larger than
// the model gives a single cell, i.e. the brute-force search (used by the tests).
DetectionReport detect_contacts_with_cell(Model& m, bool initial, double cell_size);

// --- rings and the edge grid ---

// Ring bookkeeping of all blocks: the block owning each ring position, and the neighbouring ring
// positions around that block's ring.
struct Ring {
  std::vector<Index> owner;  // block of each ring position
  Index next(const Model& m, Index p) const {
    const Index b = owner[p];
    return p + 1 < m.blocks.ring_offset[b + 1] ? p + 1 : m.blocks.ring_offset[b];
  }
  Index prev(const Model& m, Index p) const {
    const Index b = owner[p];
    return p > m.blocks.ring_offset[b] ? p - 1 : m.blocks.ring_offset[b + 1] - 1;
  }
};

// Takes the blocks' rings; gives their Ring and sets m.blocks.ring_pos (gridpoint -> ring position,
// -1 off the boundaries), which the per-step update and the later stages read.
Ring index_rings(Model& m);

// Boundary edges of all blocks in a uniform grid of cells (CSR). Edge p is ring position p: from
// ring_gp[p] to the next gridpoint of the same ring.
struct EdgeGrid {
  double x0 = 0, y0 = 0, h = 1;
  Index nx = 1, ny = 1;
  std::vector<Index> start;  // size nx*ny+1
  std::vector<Index> edges;

  Index cx(double x) const { return std::clamp<Index>(static_cast<Index>(std::floor((x - x0) / h)), 0, nx - 1); }
  Index cy(double y) const { return std::clamp<Index>(static_cast<Index>(std::floor((y - y0) / h)), 0, ny - 1); }
};

// The default cell size: the larger of 6 d and the mean boundary edge length.
double default_cell_size(const Model& m, const Ring& ring);

// Takes the current positions and a cell size h; gives every boundary edge binned in each cell its
// bounding box touches. The cell size grows (doubling) until there are at most about 4 cells per edge.
EdgeGrid build_edge_grid(const Model& m, const Ring& ring, double h);

// Edges (ring positions) with a cell within `radius` of (px, py), as (block, ring position), sorted
// and unique, excluding block `skip`: a superset of the edges within `radius` of the point.
void query_edges(const EdgeGrid& g, const Ring& ring, double px, double py, double radius, Index skip,
                 std::vector<std::pair<Index, Index>>& out);

// --- scales ---

// Lengths of one detection, all from the rounding length d (never from the model's own edges: a
// rank's local model has other edges than the whole model, and a tolerance that differed between them
// would make contact decisions near a threshold depend on the partition).
struct DetectionScales {
  double d = 0;
  double tol = 0;           // absolute round-off allowance on distances, well below any physical gap
  double query_radius = 0;  // grid radius of a corner's search, 3 d + 2 tol (before deepening)
  double coincide = 0;      // reference positions closer than this are one point of the mesh (twins)
};
DetectionScales detection_scales(double d);

// --- stage: query-radius deepening ---

// How far a corner's search reaches from its point: B's edges within `dist` of it (squared, with its
// margin), found through grid cells within `grid_radius` (covering `dist` with tol to spare).
struct Reach {
  double grid_radius = 0, dist2 = 0;
};

// Takes the previous contact list (history) and the gridpoints' ring positions; gives, per ring
// position, how much farther than 3 d its corner searches: its deepest old overlap beyond d, shared
// with a matched twin (absorbed into its keeper), 0 within d. The same on every rank (history).
std::vector<double> query_deepening(const Model& m, const Contacts& old);

// The reach of a corner deepened by `extra` (>= 0); extra = 0 gives the 3 d reach bit for bit.
Reach corner_reach(const DetectionScales& s, double extra);

// --- stage: candidate search ---

// A corner of block a (gridpoint `corner`, ring position ka) within d of block b's rounded boundary,
// named by its key (corner gid, block b gid).
struct Candidate {
  GlobalId key_corner, key_block;
  Index corner, a, b, ka;
  Geometry g;
};

// Takes the point (px, py) of a corner of block `a` and its reach; gives in `out` the edges (block,
// local ring index) of every other block whose straight segment lies within reach.dist2 of the point,
// sorted by block, then edge. `scratch` holds the grid query. Exact: the set does not depend on the
// grid's cell size.
void edges_within_reach(const Model& m, const EdgeGrid& grid, const Ring& ring, double px, double py, Index a,
                        const Reach& reach, std::vector<std::pair<Index, Index>>& scratch,
                        std::vector<std::pair<Index, Index>>& out);

// Takes the grid and each ring position's deepening; gives every (corner, block) pair whose contact
// geometry has gap <= d + tol, sorted by key (corner gid, block b gid), keys unique.
std::vector<Candidate> find_candidates(const Model& m, const Ring& ring, const EdgeGrid& grid,
                                       const std::vector<double>& deeper, const DetectionScales& s);

// Index of the candidate with key (corner gid, block gid) in the sorted list, or -1.
std::ptrdiff_t find_candidate(const std::vector<Candidate>& found, GlobalId corner, GlobalId block);

// --- stage: contact lengths ---

// Per candidate: its tributary length and whether it is lone (its edges' in-contact part below half
// its shorter adjacent edge, topped up to that).
struct ContactLengths {
  std::vector<double> length;
  std::vector<char> lone;
};

// Takes the sorted candidates; gives their contact lengths (docs/theory-contacts.md section 3): of
// the corner's two half-edges, the part over block B, less half the part that B's corners carry too,
// so that the two sides of a joint add up to its length once. Every length moves continuously with the
// gridpoints.
ContactLengths contact_lengths(const Model& m, const Ring& ring, const EdgeGrid& grid,
                               const std::vector<Candidate>& found, const DetectionScales& s);

// The candidate (Q, A) of f's facing-edge end Q when Q had the reference position of f's corner P
// (the other half of a matched pair of the mesh); -1 when Q is elsewhere or has none.
std::ptrdiff_t coincident_partner(const Model& m, const std::vector<Candidate>& found, const Candidate& f, Index q,
                                  const DetectionScales& s);

// --- the previous contact list ---

// The previous contact list by key (corner gid, block b gid), and the keys of its absorbed twins.
struct OldContacts {
  const Contacts* list = nullptr;
  std::vector<std::pair<GlobalId, GlobalId>> key;  // per old contact
  std::vector<std::size_t> order;                  // old contacts sorted by key
  std::vector<std::pair<GlobalId, GlobalId>> absorbed_twins;  // (twin corner gid, block a gid), sorted

  // Index of the old contact with that key, or -1.
  std::ptrdiff_t find(GlobalId corner, GlobalId block) const;
  // Whether (corner, block) was a corner absorbed into its twin at the last detection.
  bool was_absorbed_twin(GlobalId corner, GlobalId block) const;
};
OldContacts index_old_contacts(const Model& m, const Contacts& old);

// --- stage: twin merging ---

// Candidates after twin merging: the kept ones in key order, with their lengths (a keeper carrying
// its twin's too) and the gid of the twin each absorbed (-1 for none).
struct MergedCandidates {
  std::vector<Candidate> found;
  ContactLengths lengths;
  std::vector<GlobalId> twin_of;
};

// Takes the sorted candidates, their lengths and the previous list; gives the list in which each
// matched pair of the mesh (a corner P whose facing edge ends at Q, Q at P's reference position, both
// found) that is still together (slid apart along the joint by at most d), was not split at the last
// detection and is no takeover across a gap difference beyond d, is one contact: the keeper (rounded
// at rest if only one is, else the smaller corner gid) with both lengths. Candidate order is kept.
MergedCandidates merge_twins(const Model& m, const Ring& ring, std::vector<Candidate> found, ContactLengths lengths,
                             const OldContacts& old, bool initial, const DetectionScales& s);

// --- stage: the new contact list ---

// Takes the merged candidates and the previous list; gives m.contacts in key order, with the history
// (forces, shear, state, failure, gap_ref, applied length) of every contact whose key persists, or whose
// absorbed twin's key persisted (keeper changed: shear reversed), and the birth state of the others.
DetectionReport build_contact_list(Model& m, const MergedCandidates& merged, const OldContacts& old, bool initial);

}  // namespace archdem::contact
