#pragma once
// Hinges of the arch ring found from joint opening (the four-hinge mechanism of the paper).
#include <string>
#include <vector>

#include "archdem/model.hpp"

namespace archdem {

struct Hinge {
  int joint = -1;          // 0 = left springing, k = between voussoirs k-1 and k (in block-id order)
  double x = 0, y = 0;     // position of the pivot (the closed end of the joint), m
  std::string face;        // "intrados" or "extrados": the face the joint pivots about
  double opening = 0;      // largest opening of the joint at the other face, m
  double open_fraction = 0;  // share of the joint length that carries no compression
};

struct RingJoint {
  Index block_lo = -1, block_hi = -1;  // voussoir (or abutment) on each side
  std::vector<Index> contacts;
};

// Joints of the ring: pairs of blocks with contacts where at least one side is a voussoir, ordered
// along the ring (voussoirs in block order; springing joints at both ends).
std::vector<RingJoint> ring_joints(const Model& m);

// A joint is a hinge when at least `min_open_fraction` of its length, counted from one face, is open
// (carries no compression) and the opening there exceeds `min_opening` (m). Hinge joints pivoting
// about the same face at most `merge_within` joints apart, with no hinge about the other face between
// them, are one hinge (the one opening most): a hinge spread over a few joints (docs/validation.md).
// merge_within = 1 merges only consecutive joints.
std::vector<Hinge> find_hinges(const Model& m, double min_open_fraction = 0.5, double min_opening = 1e-4,
                               int merge_within = 3);

}  // namespace archdem
