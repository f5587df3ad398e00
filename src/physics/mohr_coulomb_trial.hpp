#pragma once
// The elastic trial and yield test of the Mohr–Coulomb law (zone_mohr_coulomb.cpp), inline so that the
// zone kernel decides "elastic" without a call: most backfill zones are inside the yield surface on most
// steps, and there the law is a few products, one square root and two comparisons. Only the plastic
// return (mohr_coulomb_return) is out of line. Equations: docs/theory-zone-laws.md, section 2.
#include <array>
#include <cmath>
#include <cstdint>

#include "archdem/model.hpp"  // kZoneElastic
#include "archdem/zone_law.hpp"

namespace archdem::detail {

struct MohrCoulombTrial {
  Stress2D t;                         // elastic trial stress
  double centre = 0, half_diff = 0;   // of the in-plane pair
  double radius = 0;                  // half the in-plane principal difference
  std::array<double, 3> v{};          // trial principal stresses by identity: 0 = a, 1 = b, 2 = zz
  int i1 = 0, i3 = 0;                 // identities of the minor (s1) and major (s3) stress
};

// Elastic trial of increment de from stress s; true when it is inside the yield surface (then tr.t is
// the new stress).
[[gnu::always_inline]] inline bool mohr_coulomb_trial(const ZoneLawConstants& k, const StrainIncrement& de,
                                                     const Stress2D& s, MohrCoulombTrial& tr) {
  const double lambda_lame = k.alpha2;  // K - 2G/3 is the Lame constant lambda
  const double lambda_vol = lambda_lame * (de.xx + de.yy);
  Stress2D& t = tr.t;
  t.xx = s.xx + lambda_vol + k.two_shear * de.xx;
  t.yy = s.yy + lambda_vol + k.two_shear * de.yy;
  t.xy = s.xy + k.two_shear * de.xy;
  t.zz = s.zz + lambda_vol;
  // Principal stresses of the in-plane pair (a <= b) and szz as the third.
  tr.centre = 0.5 * (t.xx + t.yy);
  tr.half_diff = 0.5 * (t.xx - t.yy);
  // sqrt, not hypot: stresses are far from overflow and hypot's care costs a library call per zone.
  tr.radius = std::sqrt(tr.half_diff * tr.half_diff + t.xy * t.xy);
  tr.v = {tr.centre - tr.radius, tr.centre + tr.radius, t.zz};
  // Identities of the minor (s1) and major (s3) stress: the first strict minimum and maximum in the
  // order a, b, zz, and if all three are equal the pair (a, b). Since a <= b always (centre -+ radius),
  // that is the two selects below, without the scan's data-dependent loads and branches: minor is zz
  // if zz < a, else a; major is zz if zz > b, else b, except a when a == b > zz (the scan keeps its
  // first maximum). NaN compares false either way.
  const double a = tr.v[0], b = tr.v[1], zz = tr.v[2];
  const int minor = zz < a ? 2 : 0;
  const int major = zz > b ? 2 : (a == b && zz < a ? 0 : 1);
  tr.i1 = minor;
  tr.i3 = major;
  const double s1 = zz < a ? zz : a;
  const double s3 = zz > b ? zz : b;  // a when major is a: then a == b
  const double f_shear = s3 * k.n_phi - k.two_c_sqrt_nphi - s1;
  const double f_tension = s3 - k.sigma_t;
  return f_shear <= 0.0 && f_tension <= 0.0;
}

// The plastic return from a trial outside the yield surface: writes s, returns the "now" bits.
std::uint8_t mohr_coulomb_return(const ZoneLawConstants& k, const MohrCoulombTrial& tr, Stress2D& s);

// The Mohr–Coulomb update of stress s by increment de: the trial, and the return if it yields.
// Returns the "now" bits (kZoneElastic when it stays elastic).
[[gnu::always_inline]] inline std::uint8_t mohr_coulomb_update(const ZoneLawConstants& k, const StrainIncrement& de,
                                                              Stress2D& s) {
  MohrCoulombTrial tr;
  if (mohr_coulomb_trial(k, de, s, tr)) {
    s = tr.t;
    return kZoneElastic;
  }
  return mohr_coulomb_return(k, tr, s);
}

}  // namespace archdem::detail
