#pragma once
// Contact detection and contact geometry (paper 2.2, eq 6). No MPI, no I/O.
// Every boundary gridpoint of a block is a "corner"; it forms a point contact with every other block
// whose rounded boundary lies within the rounding length d of it (corner-edge when the nearest feature
// of the other block is the flat part of an edge, corner-corner when it is a rounded corner).
#include "archdem/model.hpp"

namespace archdem {

struct DetectionReport {
  Index contacts = 0;
  Index corner_edge = 0, corner_corner = 0;
  Index kept = 0, created = 0, deleted = 0;  // against the previous contact list
  Index born_overlapping = 0;  // created after the start already overlapping B (force-free at birth)
};

// (Re)build m.contacts from current positions, using cell-space binning of block boundary edges.
// Contacts already present (same key: corner gridpoint gid, block_b gid) keep fn, fs, us, state, failed,
// gap_ref. New contacts: gap_ref = gap when `initial` (the initial geometry is stress-free and bonded),
// otherwise failed = 1 (a new touching has no bond: residual strengths) and gap_ref = 0, or the birth
// gap for a contact born overlapping (force-free at birth; its reference closes up to 0 while it is open).
// Contact lengths: of the corner's two half-edges, the part over block B, less half the part that B's
// corners carry too, so lengths add up to the joint length once; continuous in the positions
// (docs/theory-contacts.md section 3). Joint material from m.interface_joint[interface_kind(kind A, kind B)].
// Output order: sorted by (corner gid, block_b gid) so that results do not depend on detection order.
DetectionReport detect_contacts(Model& m, bool initial);

// Recompute, from current positions, the geometry (facing edge, xi, normal, gap, type) of the existing
// contacts. Called every step; cheap (looks only at the edges of block B next to the current one).
// Without `travel`: every contact, and none is left asleep (wake = 0).
// With `travel` (the solver's sum over steps of the largest gridpoint move, kernels.hpp): a contact whose
// wake is above it is skipped, and an open contact sets its wake from its opening margin
// (kContactSleepLipschitz). The forces do not change: a skipped contact is one that carries no force now
// and could not have closed since.
void update_contact_geometry(Model& m);
void update_contact_geometry(Model& m, double travel);

}  // namespace archdem
