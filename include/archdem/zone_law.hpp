#pragma once
// Zone constitutive laws as stateless functions (no MPI, no I/O, no allocation).
// Sign convention: tension positive. Plane strain: the out-of-plane strain increment is zero,
// the out-of-plane stress szz evolves and takes part in the Mohr–Coulomb yield test.
#include <cstdint>

#include "archdem/materials.hpp"

namespace archdem {

struct Stress2D {
  double xx = 0, yy = 0, xy = 0, zz = 0;  // Pa
};

// Strain increment in the plane (tensor components: xy is half the engineering shear strain).
struct StrainIncrement {
  double xx = 0, yy = 0, xy = 0;
};

// Isotropic linear elasticity, plane strain. Returns kZoneElastic (0).
std::uint8_t zone_elastic(const ZoneMaterial& m, const StrainIncrement& de, Stress2D& s);

// Mohr–Coulomb with tension cut-off, non-associated flow (dilation psi), plane strain, as in FLAC/UDEC:
// elastic trial, principal stresses (in-plane pair plus szz), return to the shear or tension surface
// in principal space, rotate back. Returns ZoneState "now" bits (kZoneShearNow, kZoneTensionNow).
std::uint8_t zone_mohr_coulomb(const ZoneMaterial& m, const StrainIncrement& de, Stress2D& s);

// Dispatch on m.law.
inline std::uint8_t zone_law(const ZoneMaterial& m, const StrainIncrement& de, Stress2D& s) {
  return m.law == ZoneLaw::MohrCoulomb ? zone_mohr_coulomb(m, de, s) : zone_elastic(m, de, s);
}

}  // namespace archdem
