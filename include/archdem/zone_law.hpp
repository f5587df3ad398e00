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

// Checks a zone material for its law (InputError naming the property, as the laws above do).
void check_zone_material(const ZoneMaterial& m);

// Constants of a zone law derived from its material once (moduli, N_phi, N_psi, the tension cap...),
// so that the per-zone update has no trigonometry, no divisions of moduli and no checks. The material
// must have passed check_zone_material.
struct ZoneLawConstants {
  ZoneLaw law = ZoneLaw::Elastic;
  double lame = 0, two_g = 0;               // elastic: lambda, 2G (as ZoneMaterial computes them)
  double alpha1 = 0, alpha2 = 0;            // Mohr-Coulomb: K + 4G/3, K - 2G/3
  double two_shear = 0;                     // 2G
  double n_phi = 1, n_psi = 1, two_c_sqrt_nphi = 0, sigma_t = 0, alpha_p = 0, sigma_p = 0, cohesion = 0;
};
ZoneLawConstants zone_law_constants(const ZoneMaterial& m);

// The laws with precomputed constants: bitwise the same as the material forms above.
std::uint8_t zone_law(const ZoneLawConstants& k, const StrainIncrement& de, Stress2D& s);

}  // namespace archdem
