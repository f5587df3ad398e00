// The last two stages of detection (detection_stages.hpp): twin merging and the new contact list
// with the history carried over by key (corner gid, block B gid).
#include <algorithm>
#include <cmath>
#include <string>

#include "contact/detection_stages.hpp"

namespace archdem::contact {

namespace {

// Whether the matched pair (f, its twin candidate t, whose corner is f's facing-edge end q) still
// shares its point: P and Q have not slid apart along the joint by more than d. Along the joint: the
// edge of A from P to its neighbour that was matched with Q's neighbour on B (the shared edge of the
// mesh); without one, the full distance |P - Q|. (|P - Q| also counts the overlap, which at soft
// joints under load reaches d; the contact normals are no guide, a corner-corner normal turns with
// the overlap.)
bool still_together(const Model& m, const Ring& ring, const Candidate& f, Index q, const DetectionScales& s) {
  const Blocks& bl = m.blocks;
  const double sx = m.gp.x[q] - m.gp.x[f.corner], sy = m.gp.y[q] - m.gp.y[f.corner];
  double slid = std::hypot(sx, sy);
  const Index kq = bl.ring_pos[q];
  const Index ep[2][2] = {{bl.ring_gp[ring.next(m, f.ka)], bl.ring_gp[ring.prev(m, kq)]},
                          {bl.ring_gp[ring.prev(m, f.ka)], bl.ring_gp[ring.next(m, kq)]}};
  for (const auto& [pa, qb] : ep) {
    if (std::hypot(m.gp.x0[pa] - m.gp.x0[qb], m.gp.y0[pa] - m.gp.y0[qb]) > s.coincide) continue;
    const double tx = m.gp.x[pa] - m.gp.x[f.corner], ty = m.gp.y[pa] - m.gp.y[f.corner];
    const double tl = std::hypot(tx, ty);
    if (tl > 0) slid = std::abs(sx * tx + sy * ty) / tl;
    break;
  }
  return !(slid > s.d);
}

// Whether candidate x's corner is rounded in the reference geometry.
bool candidate_rounded_at_rest(const Model& m, const Candidate& x) {
  return rounded_at_rest(m, x.a, x.ka - m.blocks.ring_offset[x.a]);
}

// The keeper of a pair that may merge: index into found (i or j), or -1 when the pair stays two
// contacts by its history. The choice uses only the reference and current geometry (the same on
// every rank, docs/parallel.md) and, for a pair that has split, the previous contact list (history,
// carried like the forces); neither follows a quantity that swings with vibration: each change of the
// choice changes the force at once, and a choice that followed the deeper gap and the distance
// |P - Q| made changes that created energy on balance, a pump that kept elastic Voronoi fills
// vibrating under the platen (docs/theory-contacts.md section 3).
std::ptrdiff_t twin_keeper(const Model& m, const std::vector<Candidate>& found, std::size_t i, std::size_t j,
                           const OldContacts& old, bool initial, double d) {
  const Candidate& f = found[i];
  // A pair split at the last detection (it slid apart by d) stays two contacts until one of them goes
  // (the joint opens). Under the platen a pair that crept to a slide of about d and merged and split
  // at alternate re-detections moved its second tributary length between two corners that overlap
  // differently (0.75 and 2.65 mm on model 3 at 20 cm), and the alternation pumped energy into the joint.
  const bool old_i = old.find(f.key_corner, f.key_block) >= 0;
  const bool old_j = old.find(found[j].key_corner, found[j].key_block) >= 0;
  if (!initial && old_i && old_j) return -1;
  // The keeper is the one rounded at rest if only one is: it touches the other's flat part; the other,
  // a flat or reflex vertex measured as a point, lies d' tan(theta/4) off the rounded corner's arc and
  // would never close (the end of an interface). Otherwise the smaller corner gid (two rounded
  // corners, each measured from its arc, both have gap 0 at rest).
  const bool ri = candidate_rounded_at_rest(m, f), rj = candidate_rounded_at_rest(m, found[j]);
  const bool keep_i = ri != rj ? ri : f.key_corner < found[j].key_corner;
  // No takeover across a gap: a keeper without a contact of its own at the last detection takes over
  // its twin's history, forces included, which is continuous only while the two stand at one point.
  // Where their gaps differ by more than d they do not (a junction: the twin 1.3 d inside A, the
  // keeper 0.9 d off B), and the taken-over force would meet the keeper's open gap: released at once,
  // the twin's spring energy and more lost, at every re-detection while the keeper's gap swings about
  // d (-455 J/m on model 3 at 50 cm, seed 2; tests/unit/data/twin-junction-50cm.txt holds that
  // junction). The two stay separate contacts, each with its own history, as a split pair does.
  const bool old_keep = keep_i ? old_i : old_j, old_drop = keep_i ? old_j : old_i;
  if (!initial && !old_keep && old_drop && std::abs(f.g.gap - found[j].g.gap) > d) return -1;
  return keep_i ? static_cast<std::ptrdiff_t>(i) : static_cast<std::ptrdiff_t>(j);
}

}  // namespace

// Twins: a corner P of A whose facing edge on B ends at a gridpoint Q of B that had the same reference
// position as P (a matched pair of the mesh) gives two candidates, (P, B) and (Q, A), at one physical
// point. They become one contact carrying both lengths, so that the end of an interface, where one of
// the two faces a rounded corner and stays apart, is not lost. If the keeper's candidate is not found,
// the other takes over its twin's history (build_contact_list).
MergedCandidates merge_twins(const Model& m, const Ring& ring, std::vector<Candidate> found, ContactLengths lengths,
                             const OldContacts& old, bool initial, const DetectionScales& s) {
  std::vector<GlobalId> twin_of(found.size(), -1);
  std::vector<char> absorbed(found.size(), 0);
  std::vector<double>& length = lengths.length;
  for (std::size_t i = 0; i < found.size(); ++i) {
    if (absorbed[i] || twin_of[i] >= 0) continue;
    const auto& f = found[i];
    for (Index q : {f.g.e0, f.g.e1}) {
      const std::ptrdiff_t j = coincident_partner(m, found, f, q, s);
      if (j < 0 || absorbed[j] || twin_of[j] >= 0) continue;
      if (!still_together(m, ring, f, q, s)) continue;
      const std::ptrdiff_t keeper = twin_keeper(m, found, i, static_cast<std::size_t>(j), old, initial, s.d);
      if (keeper < 0) continue;
      const std::size_t keep = static_cast<std::size_t>(keeper);
      const std::size_t drop = keep == i ? static_cast<std::size_t>(j) : i;
      absorbed[drop] = 1;
      length[keep] += length[drop];
      twin_of[keep] = found[drop].key_corner;
      break;
    }
  }
  MergedCandidates out;  // the absorbed candidates dropped, order kept
  for (std::size_t i = 0; i < found.size(); ++i)
    if (!absorbed[i]) {
      out.found.push_back(found[i]);
      out.lengths.length.push_back(length[i]);
      out.lengths.lone.push_back(lengths.lone[i]);
      out.twin_of.push_back(twin_of[i]);
    }
  return out;
}

namespace {

// The joint material of the interface between blocks a and b (m.interface_joint by their kinds).
Index joint_between(const Model& m, Index a, Index b) {
  const Blocks& bl = m.blocks;
  const BlockKind ka = bl.kind[a], kb = bl.kind[b];
  const Index joint = m.interface_joint[static_cast<int>(interface_kind(ka, kb))];
  if (joint < 0 || joint >= static_cast<Index>(m.joint_materials.size()))
    throw InputError("no joint material for the interface between block " + std::to_string(bl.gid[a]) +
                     " (kind " + std::to_string(static_cast<int>(ka)) + ") and block " + std::to_string(bl.gid[b]) +
                     " (kind " + std::to_string(static_cast<int>(kb)) + "), interface kind " +
                     std::to_string(static_cast<int>(interface_kind(ka, kb))));
  return joint;
}

// Contact i keeps the history of old contact o; shear_sign -1 when it is the twin's (its normal
// points the other way, so its shear too). gap: contact i's gap now.
void carry_history(Contacts& c, std::size_t i, const Contacts& old, std::size_t o, double shear_sign, double gap) {
  c.gap_ref[i] = old.gap_ref[o];
  c.fn[i] = old.fn[o];
  c.fs[i] = shear_sign * old.fs[o];
  c.us[i] = shear_sign * old.us[o];
  c.state[i] = old.state[o];
  c.failed[i] = old.failed[o];
  c.dilation[i] = o < old.dilation.size() ? old.dilation[o] : 0.0;
  // The length the force uses moves to the new tributary length gradually (contact_forces): a
  // ring-joint end whose share doubled at a re-detection would double its force in one step and ring.
  c.length[i] = old.length[o];
  // A contact born overlapping keeps its birth overlap force-free until it lets go: while it is open
  // its reference closes up to the gap (never past 0), with no force before or after, so a later
  // closing pushes from contact again.
  if (c.failed[i] && (c.state[i] & kContactOpen) && c.gap_ref[i] < 0.0 && gap > c.gap_ref[i])
    c.gap_ref[i] = std::min(0.0, gap);
}

// Birth state of new contact i with gap `gap`. In the initial geometry, points that touch (gap within
// 1e-3 d: matched or collinear boundaries) are bonded and stress-free (gap_ref = gap). Points that are
// only near (inside the rounding distance but apart, e.g. a gridpoint facing a rounded corner) are not
// bonded and carry force only once they close: giving them gap_ref = gap would let a separated point
// push, which locks sliding blocks. A touching formed later has no bond either.
void start_contact(Contacts& c, std::size_t i, double gap, double d, bool initial, bool absorbed_twin,
                   DetectionReport& rep) {
  const double birth_tol = 1e-3 * d;
  const bool bonded = initial && gap <= birth_tol;
  c.gap_ref[i] = bonded ? gap : 0.0;
  c.failed[i] = bonded ? 0 : 1;
  if (initial || !(gap < -birth_tol)) return;
  // Born overlapping: a corner that was already inside B when its contact appeared (the remap trigger
  // keeps a corner that approaches B from closing past d unseen, so this is a corner whose nearest
  // feature of B changed, or the second corner of a twin pair that slid apart). With gap_ref = 0 it
  // would push with kn (overlap) L at once, spring energy from nothing (1.5 kJ/m in one contact of
  // model 2 at 20 cm). A twin's second corner was carried by the keeper's length, which now moves off
  // gradually: its own length moves on gradually as well. Any other starts force-free at its birth
  // overlap (gap_ref = gap), as UDEC's incremental normal force starts from zero, and resists only
  // further closing.
  if (absorbed_twin) {
    c.length[i] = 0.0;
  } else {
    c.gap_ref[i] = gap;
    ++rep.born_overlapping;
  }
}

}  // namespace

DetectionReport build_contact_list(Model& m, const MergedCandidates& merged, const OldContacts& old, bool initial) {
  const Blocks& bl = m.blocks;
  const std::vector<Candidate>& found = merged.found;
  DetectionReport rep;
  Contacts& c = m.contacts;
  c = Contacts{};
  c.resize(found.size());
  for (std::size_t i = 0; i < found.size(); ++i) {
    const auto& f = found[i];
    const Index joint = joint_between(m, f.a, f.b);
    c.corner[i] = f.corner;
    c.block_a[i] = f.a;
    c.block_b[i] = f.b;
    c.e0[i] = f.g.e0;
    c.e1[i] = f.g.e1;
    c.type[i] = f.g.type;
    c.xi[i] = f.g.xi;
    c.nx[i] = f.g.nx;
    c.ny[i] = f.g.ny;
    c.gap[i] = f.g.gap;
    c.length[i] = c.length_target[i] = merged.lengths.length[i];
    c.joint[i] = joint;
    c.twin[i] = merged.twin_of[i];
    (f.g.type == ContactType::CornerCorner ? rep.corner_corner : rep.corner_edge)++;
    std::ptrdiff_t found_old = old.find(f.key_corner, f.key_block);
    double shear_sign = 1.0;
    if (found_old < 0 && merged.twin_of[i] >= 0) {  // the keeper changed: take over the twin's history
      found_old = old.find(merged.twin_of[i], bl.gid[f.a]);
      shear_sign = -1.0;
    }
    if (found_old >= 0) {
      carry_history(c, i, *old.list, static_cast<std::size_t>(found_old), shear_sign, f.g.gap);
      ++rep.kept;
    } else {
      start_contact(c, i, f.g.gap, m.rounding, initial, old.was_absorbed_twin(f.key_corner, f.key_block), rep);
      ++rep.created;
    }
    // Geometry, not history: a kept contact's lone bit is that of this detection.
    const bool lone = merged.lengths.lone[i] != 0;
    c.state[i] = static_cast<std::uint8_t>(lone ? (c.state[i] | kContactLone) : (c.state[i] & ~kContactLone));
  }
  rep.contacts = static_cast<Index>(found.size());
  rep.deleted = static_cast<Index>(old.list->size()) - rep.kept;
  return rep;
}

}  // namespace archdem::contact
