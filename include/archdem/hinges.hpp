#pragma once
// Hinges of the arch ring found from joint opening (the four-hinge mechanism of the paper).
#include <span>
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

// A joint of the ring and its two faces. The meshes give both faces of a joint matched gridpoints
// (every block has its own copy of a shared boundary point, src/geometry/mesh.cpp), so the joint is
// measured by pairs (gridpoint of block_lo, gridpoint of block_hi) that coincide in the reference
// configuration (x0, y0): the faces exist whether or not contacts currently join them.
struct RingJoint {
  Index block_lo = -1, block_hi = -1;  // voussoir (or abutment) on each side
  std::vector<Index> contacts;         // the contacts between the two blocks now (may be none)
  // Matched face pairs ordered from the intrados to the extrados: gridpoints of block_lo and of
  // block_hi, and the tributary length of each pair along the joint in the reference configuration
  // (half the distance to each neighbouring pair; the lengths add up to the joint length), m.
  std::vector<Index> face_lo, face_hi;
  std::vector<double> face_length;
  // +1 or -1: the joint normal n = normal_sign * (-t_y, t_x), with t the direction from the intrados
  // to the extrados end, points from block_lo into block_hi.
  double normal_sign = 1.0;
};

// Joints of the ring: pairs of blocks with matched face gridpoints (at least two pairs, so the joint
// has a length) where at least one side is a voussoir and the other a voussoir, abutment or base,
// ordered along the ring (voussoirs in block order; springing joints at both ends). Uses the
// reference positions, the block kinds and rings only; `contacts` lists m.contacts between the blocks.
std::vector<RingJoint> ring_joints(const Model& m);

// The current state of one face pair of a joint.
struct JointFaceState {
  double x_lo = 0, y_lo = 0, x_hi = 0, y_hi = 0;  // current positions of the two gridpoints, m
  // 1: a contact of the pair carries compression (fn > 0); 0: the pair has contacts, none in
  // compression; -1: no contact joins the pair.
  int compression = -1;
};

// A joint is a hinge when at least `min_open_fraction` of its length, counted from one face, is open
// (carries no compression) and the opening there exceeds `min_opening` (m). Hinge joints pivoting
// about the same face at most `merge_within` joints apart, with no hinge about the other face between
// them, are one hinge (the one opening most): a hinge spread over a few joints (docs/validation.md).
// merge_within = 1 merges only consecutive joints.
// A face pair's opening is the separation of its two gridpoints along the current joint normal
// (positive = open). A pair is open when its opening exceeds `min_opening`, whatever the contacts;
// otherwise it is closed when one of its contacts is in compression, or, without a contact, when the
// two faces overlap (opening <= 0).
std::vector<Hinge> find_hinges(const Model& m, double min_open_fraction = 0.5, double min_opening = 1e-4,
                               int merge_within = 3);
// The same on given joints (ring_joints) and the states of their face pairs, all joints' pairs in
// order (joint 0's pairs from the intrados, then joint 1's, ...).
std::vector<Hinge> find_hinges(std::span<const RingJoint> joints, std::span<const JointFaceState> faces,
                               double min_open_fraction = 0.5, double min_opening = 1e-4, int merge_within = 3);
// The face-pair states of `joints` in the current state of `m` (the model the joints were found in).
std::vector<JointFaceState> joint_face_states(const Model& m, std::span<const RingJoint> joints);

}  // namespace archdem
