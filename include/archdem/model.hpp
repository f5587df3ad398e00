#pragma once
// The model in structure-of-arrays form. Every entity has a position in its container (Index) and a
// global id (GlobalId) that stays the same across ranks, files and restarts. In a serial run, and in
// the case file, gid == index.
#include <array>
#include <string>
#include <type_traits>
#include <vector>

#include "archdem/materials.hpp"
#include "archdem/types.hpp"

namespace archdem {

// What a per-entity field holds: a plain value, or a local index of a gridpoint or a block (which
// code moving entities between index spaces, such as the decomposition's local <-> global maps and
// its gather by gid, must translate).
enum class FieldRole : std::uint8_t { Value, Gridpoint, Block };

struct Gridpoints {
  std::vector<GlobalId> gid;
  std::vector<double> x, y;        // current position, m
  std::vector<double> x0, y0;      // reference (initial) position, m
  std::vector<double> ux, uy;      // displacement from the reference position, m
  std::vector<double> vx, vy;      // velocity at t - dt/2, m/s
  std::vector<double> mass;        // lumped mass per unit width, kg/m (from zones)
  std::vector<double> fx, fy;      // unbalanced force of the current step, N/m
  std::vector<double> fx_load, fy_load;  // applied external load (besides gravity), N/m
  std::vector<std::uint8_t> fix;   // Fixity bits
  std::vector<double> vx_fix, vy_fix;    // prescribed velocity on fixed dofs (0 = fixed), m/s
  std::vector<double> rx, ry;      // reaction on fixed / prescribed dofs, N/m
  std::vector<Index> block;        // owning block

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
};

// The gridpoint state that evolves during a run and is saved in checkpoints and gathered across ranks,
// in a fixed order: f(name, member pointer, role) per field. Not in it: gid (the key), x0/y0 and block
// (from the case), fx/fy (recomputed every step).
template <class F>
constexpr void for_each_gridpoint_state_member(F&& f) {
  using G = Gridpoints;
  using enum FieldRole;
  f("x", &G::x, Value); f("y", &G::y, Value); f("ux", &G::ux, Value); f("uy", &G::uy, Value);
  f("vx", &G::vx, Value); f("vy", &G::vy, Value); f("mass", &G::mass, Value);
  f("fx_load", &G::fx_load, Value); f("fy_load", &G::fy_load, Value); f("fix", &G::fix, Value);
  f("vx_fix", &G::vx_fix, Value); f("vy_fix", &G::vy_fix, Value); f("rx", &G::rx, Value); f("ry", &G::ry, Value);
}

// Plastic state bits of a zone, kept for plots like the paper's Figure 12.
enum ZoneState : std::uint8_t {
  kZoneElastic = 0,
  kZoneShearNow = 1,     // at the yield surface in shear this step
  kZoneTensionNow = 2,   // at the tension cut-off this step
  kZoneShearPast = 4,    // yielded in shear in the past
  kZoneTensionPast = 8,  // failed in tension in the past
};

struct Zones {
  std::vector<GlobalId> gid;
  std::vector<std::array<Index, 3>> gp;  // counter-clockwise gridpoints
  std::vector<Index> material;           // into Model::zone_materials
  std::vector<Index> block;
  std::vector<double> sxx, syy, sxy, szz;  // Cauchy stress, Pa (tension positive); szz out of plane
  std::vector<std::uint8_t> state;         // ZoneState bits
  std::vector<double> area0;               // reference area, m^2

  std::size_t size() const { return gp.size(); }
  void resize(std::size_t n);
};

// The zone state that evolves during a run (saved in checkpoints, gathered across ranks), in a fixed
// order: f(name, member pointer, role) per field.
template <class F>
constexpr void for_each_zone_state_member(F&& f) {
  using Z = Zones;
  using enum FieldRole;
  f("sxx", &Z::sxx, Value); f("syy", &Z::syy, Value); f("sxy", &Z::sxy, Value); f("szz", &Z::szz, Value);
  f("state", &Z::state, Value);
}

struct Blocks {
  std::vector<GlobalId> gid;
  std::vector<BlockKind> kind;
  std::vector<Index> material;           // zone material of the block
  // Boundary: a counter-clockwise ring of gridpoints per block, in CSR form.
  std::vector<Index> ring_offset;        // size nblocks+1
  std::vector<Index> ring_gp;            // boundary gridpoints
  // Zones of a block, in CSR form.
  std::vector<Index> zone_offset;        // size nblocks+1
  std::vector<Index> zone_list;
  // Derived inverse of ring_gp, one entry per gridpoint: its position in ring_gp, or -1 for an
  // interior gridpoint. Built by detect_contacts (used by update_contact_geometry without searching).
  std::vector<Index> ring_pos;

  std::size_t size() const { return kind.size(); }
  Index ring_size(Index b) const { return ring_offset[b + 1] - ring_offset[b]; }
};

// Contact states (bits), kept so cracks can be drawn.
enum ContactState : std::uint8_t {
  kContactIntact = 0,
  kContactSlipNow = 1,    // slipping this step
  kContactSlipPast = 2,   // slipped at some time
  kContactTension = 4,    // opened in tension (failed) at some time
  kContactOpen = 8,       // currently separated (no normal force)
  kContactLone = 16,      // set by detection: a corner with little of its edges over B (lone-corner top-up)
};

enum class ContactType : std::uint8_t { CornerEdge = 0, CornerCorner = 1 };

// Point contacts: a boundary gridpoint ("corner") of block A against block B, either against an edge
// (e0,e1) of B at parameter xi, or against a corner of B (e0 == e1). Persisting across re-detection by
// the key (corner gridpoint gid, block B gid).
struct Contacts {
  std::vector<Index> corner;       // gridpoint of block A
  std::vector<Index> block_a, block_b;
  std::vector<Index> e0, e1;       // gridpoints of the facing edge of B (e0 == e1 for corner-corner)
  std::vector<ContactType> type;
  std::vector<double> xi;          // position along the edge, 0 at e0, 1 at e1
  std::vector<double> nx, ny;      // unit normal, from B towards A
  std::vector<double> gap;         // current gap, m (negative = overlap)
  std::vector<double> gap_ref;     // stress-free gap (initial geometry for contacts present at start), m
  std::vector<double> length;      // tributary length the law uses now (area per unit width), m
  // Tributary length of the last detection, m. `length` follows it with a time constant of
  // kContactLengthRelaxationSteps steps (kernels.hpp), so a re-detection that changes a contact's share
  // of the interface does not change its force in one step.
  std::vector<double> length_target;
  std::vector<Index> joint;        // into Model::joint_materials
  std::vector<double> fn, fs;      // normal force (compression positive) and shear force, N/m
  std::vector<double> us;          // accumulated shear displacement, m
  std::vector<std::uint8_t> state; // ContactState bits
  std::vector<std::uint8_t> failed;  // 1 once strengths dropped to residual values
  std::vector<double> dilation;    // dilatant normal displacement from slip (ContactLawState::dilation), m
  // Gid of the corner of block B that coincided with this contact's corner when both were first found
  // (a matched pair of gridpoints): the twin's contact is merged into this one, once and for good, so a
  // matched pair is one point contact carrying both tributary lengths; -1 when there is no twin.
  std::vector<GlobalId> twin;
  // Asleep while the solver's travel (kernels.hpp, kContactSleepLipschitz) is below this: the contact is
  // open by more than any motion since its last geometry update could close, and its geometry waits,
  // m. 0 (every new or re-detected contact): updated every step.
  std::vector<double> wake;

  std::size_t size() const { return corner.size(); }
  void resize(std::size_t n);
  void clear() { resize(0); }
};

// THE list of per-contact fields, in a fixed order: f(name, member pointer, role) per field. resize,
// copies between models (decomposition), the gather across ranks and the checkpoint (dataset
// /contacts/<name>) all go through it, so a new field is added here and in the struct only.
// Contacts::resize fills new entries with -1 for signed integer fields (indices and ids: "none") and
// zero otherwise.
template <class F>
constexpr void for_each_contact_member(F&& f) {
  using C = Contacts;
  using enum FieldRole;
  f("corner", &C::corner, Gridpoint);
  f("block_a", &C::block_a, Block);
  f("block_b", &C::block_b, Block);
  f("e0", &C::e0, Gridpoint);
  f("e1", &C::e1, Gridpoint);
  f("type", &C::type, Value);
  f("xi", &C::xi, Value);
  f("nx", &C::nx, Value);
  f("ny", &C::ny, Value);
  f("gap", &C::gap, Value);
  f("gap_ref", &C::gap_ref, Value);
  f("length", &C::length, Value);
  f("length_target", &C::length_target, Value);
  f("joint", &C::joint, Value);  // a material index, the same on every rank
  f("fn", &C::fn, Value);
  f("fs", &C::fs, Value);
  f("us", &C::us, Value);
  f("state", &C::state, Value);
  f("failed", &C::failed, Value);
  f("dilation", &C::dilation, Value);
  f("twin", &C::twin, Value);  // already a gid
  f("wake", &C::wake, Value);  // the solver's travel, the same on every rank
}

constexpr std::size_t contact_field_count() {
  std::size_t n = 0;
  for_each_contact_member([&](const char*, auto, FieldRole) { ++n; });
  return n;
}
// Every member of Contacts is a per-contact vector, so a field added to the struct but not to the list
// fails here.
static_assert(sizeof(Contacts) == contact_field_count() * sizeof(std::vector<double>),
              "a member of Contacts is missing from for_each_contact_member");

// The same lists applied to one object: f(name, vector&, role), the vector const when the object is.
template <class C, class F>
  requires std::is_same_v<std::remove_const_t<C>, Contacts>
void for_each_contact_field(C& c, F&& f) {
  for_each_contact_member([&](const char* name, auto member, FieldRole role) { f(name, c.*member, role); });
}
template <class G, class F>
  requires std::is_same_v<std::remove_const_t<G>, Gridpoints>
void for_each_gridpoint_state_field(G& g, F&& f) {
  for_each_gridpoint_state_member([&](const char* name, auto member, FieldRole role) { f(name, g.*member, role); });
}
template <class Z, class F>
  requires std::is_same_v<std::remove_const_t<Z>, Zones>
void for_each_zone_state_field(Z& z, F&& f) {
  for_each_zone_state_member([&](const char* name, auto member, FieldRole role) { f(name, z.*member, role); });
}

struct Model {
  Gridpoints gp;
  Zones zones;
  Blocks blocks;
  Contacts contacts;
  std::vector<ZoneMaterial> zone_materials;
  std::vector<JointMaterial> joint_materials;
  // Joint material for each interface kind (index into joint_materials), or -1 when not used.
  std::array<Index, 5> interface_joint{-1, -1, -1, -1, -1};
  double gravity_x = 0.0, gravity_y = -9.81;  // m/s^2
  double width = 1.0;          // out-of-plane width, m: used only to report full-structure forces
  double rounding = 0.0;       // rounding length d, m (contact recognition and normals only)
  std::string name;
};

// Interface kind from the kinds of two blocks (order-independent).
InterfaceKind interface_kind(BlockKind a, BlockKind b);

}  // namespace archdem
