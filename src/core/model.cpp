#include "archdem/model.hpp"

namespace archdem {

void Gridpoints::resize(std::size_t n) {
  for (auto* v : {&x, &y, &x0, &y0, &ux, &uy, &vx, &vy, &mass, &fx, &fy, &fx_load, &fy_load, &vx_fix,
                  &vy_fix, &rx, &ry})
    v->resize(n, 0.0);
  gid.resize(n, 0);
  fix.resize(n, kFree);
  block.resize(n, -1);
}

void Zones::resize(std::size_t n) {
  gid.resize(n, 0);
  gp.resize(n, {0, 0, 0});
  material.resize(n, 0);
  block.resize(n, -1);
  for (auto* v : {&sxx, &syy, &sxy, &szz, &area0}) v->resize(n, 0.0);
  state.resize(n, kZoneElastic);
}

void Contacts::resize(std::size_t n) {
  // -1 ("none") for indices and ids; zero otherwise (ContactType::CornerEdge, kContactIntact, not failed).
  for_each_contact_field(*this, [n](const char*, auto& v, FieldRole) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    if constexpr (std::is_integral_v<T> && std::is_signed_v<T>)
      v.resize(n, T{-1});
    else
      v.resize(n, T{});
  });
}

InterfaceKind interface_kind(BlockKind a, BlockKind b) {
  auto is_fill = [](BlockKind k) { return k == BlockKind::Fill || k == BlockKind::Cell; };
  auto is_ring = [](BlockKind k) { return k == BlockKind::Voussoir; };
  if (is_ring(a) && is_ring(b)) return InterfaceKind::Mortar;
  if ((is_ring(a) && is_fill(b)) || (is_fill(a) && is_ring(b))) return InterfaceKind::RingBackfill;
  if (is_fill(a) && is_fill(b)) return InterfaceKind::BackfillBackfill;
  if ((a == BlockKind::Platen && is_fill(b)) || (is_fill(a) && b == BlockKind::Platen))
    return InterfaceKind::PlatenBackfill;
  // Voussoir against abutment/base (the springing joints) behave as mortar joints.
  if ((is_ring(a) && (b == BlockKind::Abutment || b == BlockKind::Base)) ||
      (is_ring(b) && (a == BlockKind::Abutment || a == BlockKind::Base)))
    return InterfaceKind::Mortar;
  // Fill against abutment/base: soil on masonry, as the ring-backfill interface.
  if ((is_fill(a) && (b == BlockKind::Abutment || b == BlockKind::Base)) ||
      (is_fill(b) && (a == BlockKind::Abutment || a == BlockKind::Base)))
    return InterfaceKind::RingBackfill;
  return InterfaceKind::Generic;
}

}  // namespace archdem
