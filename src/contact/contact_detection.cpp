// Contact detection (paper 2.2): point contacts of every boundary gridpoint with every other block
// within the rounding length, their contact lengths, and the history carried over by key (corner gid,
// block B gid). A pipeline of the stages in detection_stages.hpp; method and parameters:
// docs/theory-contacts.md.
#include <string>
#include <utility>

#include "contact/detection_stages.hpp"

namespace archdem::contact {

namespace {

// The rounding length and the blocks' rings are usable: d >= 0, one ring offset per block and one
// more, every ring of at least 3 gridpoints. Throws InputError naming the first that is not.
void check_detection_input(const Model& m) {
  const Blocks& bl = m.blocks;
  const Index nb = static_cast<Index>(bl.size());
  const double d = m.rounding;
  if (!(d >= 0)) throw InputError("rounding length " + std::to_string(d) + " m must be >= 0");
  if (static_cast<Index>(bl.ring_offset.size()) != nb + 1)
    throw InputError("blocks: ring_offset has " + std::to_string(bl.ring_offset.size()) + " entries, expected " +
                     std::to_string(nb + 1));
  for (Index b = 0; b < nb; ++b)
    if (bl.ring_size(b) < 3)
      throw InputError("block " + std::to_string(bl.gid[b]) + " has a boundary ring of " +
                       std::to_string(bl.ring_size(b)) + " gridpoints (needs >= 3)");
}

}  // namespace

DetectionReport detect_contacts_with_cell(Model& m, bool initial, double cell_size) {
  check_detection_input(m);
  const DetectionScales s = detection_scales(m.rounding);
  const Ring ring = index_rings(m);
  const double h = cell_size > 0 ? cell_size : default_cell_size(m, ring);
  const EdgeGrid grid = build_edge_grid(m, ring, h > 0 ? h : 1.0);
  const std::vector<double> deeper = query_deepening(m, m.contacts);
  std::vector<Candidate> found = find_candidates(m, ring, grid, deeper, s);
  ContactLengths lengths = contact_lengths(m, ring, grid, found, s);
  const Contacts old = std::move(m.contacts);
  const OldContacts old_index = index_old_contacts(m, old);
  const MergedCandidates merged = merge_twins(m, ring, std::move(found), std::move(lengths), old_index, initial, s);
  return build_contact_list(m, merged, old_index, initial);
}

}  // namespace archdem::contact

namespace archdem {

DetectionReport detect_contacts(Model& m, bool initial) { return contact::detect_contacts_with_cell(m, initial, 0.0); }

}  // namespace archdem
