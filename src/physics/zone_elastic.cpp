// Isotropic linear elasticity in plane strain, incremental form (docs/theory-zone-laws.md, section 1).
#include <cmath>
#include <string>

#include "archdem/model.hpp"
#include "archdem/types.hpp"
#include "archdem/zone_law.hpp"
#include "physics/mohr_coulomb_trial.hpp"  // detail::mohr_coulomb_update

namespace archdem {

namespace {

void check_elastic_material(const ZoneMaterial& m) {
  if (!(m.young > 0.0) || !std::isfinite(m.young))
    throw InputError("zone material: Young's modulus must be finite and > 0, got " + std::to_string(m.young));
  // nu -> 0.5 makes lambda infinite (incompressible); nu <= -1 makes G negative.
  if (!(m.poisson > -1.0 && m.poisson < 0.5))
    throw InputError("zone material: Poisson's ratio must be in (-1, 0.5), got " + std::to_string(m.poisson));
}

}  // namespace

namespace detail {
void check_mohr_coulomb_material(const ZoneMaterial& m);                      // zone_mohr_coulomb.cpp
void mohr_coulomb_constants(const ZoneMaterial& m, ZoneLawConstants& k);     // zone_mohr_coulomb.cpp
}  // namespace detail

void check_zone_material(const ZoneMaterial& m) {
  if (m.law == ZoneLaw::MohrCoulomb)
    detail::check_mohr_coulomb_material(m);
  else
    check_elastic_material(m);
}

ZoneLawConstants zone_law_constants(const ZoneMaterial& m) {
  ZoneLawConstants k;
  k.law = m.law;
  k.lame = m.lame();
  k.two_g = 2.0 * m.shear();
  if (m.law == ZoneLaw::MohrCoulomb) detail::mohr_coulomb_constants(m, k);
  return k;
}

std::uint8_t zone_law(const ZoneLawConstants& k, const StrainIncrement& de, Stress2D& s) {
  if (k.law == ZoneLaw::MohrCoulomb) return detail::mohr_coulomb_update(k, de, s);
  const double lambda_vol = k.lame * (de.xx + de.yy);
  s.xx += lambda_vol + k.two_g * de.xx;
  s.yy += lambda_vol + k.two_g * de.yy;
  s.xy += k.two_g * de.xy;
  s.zz += lambda_vol;
  return kZoneElastic;
}

std::uint8_t zone_elastic(const ZoneMaterial& m, const StrainIncrement& de, Stress2D& s) {
  check_elastic_material(m);
  const double lambda = m.lame();
  const double two_g = 2.0 * m.shear();
  const double lambda_vol = lambda * (de.xx + de.yy);  // lambda times the volumetric increment (dezz = 0)
  s.xx += lambda_vol + two_g * de.xx;
  s.yy += lambda_vol + two_g * de.yy;
  s.xy += two_g * de.xy;
  s.zz += lambda_vol;
  return kZoneElastic;
}

}  // namespace archdem
