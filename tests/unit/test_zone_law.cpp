// Unit tests of the zone constitutive laws (include/archdem/zone_law.hpp, docs/theory-zone-laws.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "archdem/materials.hpp"
#include "archdem/model.hpp"
#include "archdem/types.hpp"
#include "archdem/zone_law.hpp"

namespace {

using archdem::deg2rad;
using archdem::Stress2D;
using archdem::StrainIncrement;
using archdem::ZoneLaw;
using archdem::ZoneMaterial;

ZoneMaterial elastic_material(double young, double poisson) {
  ZoneMaterial m;
  m.law = ZoneLaw::Elastic;
  m.young = young;
  m.poisson = poisson;
  return m;
}

ZoneMaterial mc_material(double young, double poisson, double phi, double c, double ft, double psi) {
  ZoneMaterial m = elastic_material(young, poisson);
  m.law = ZoneLaw::MohrCoulomb;
  m.friction_deg = phi;
  m.cohesion = c;
  m.tension = ft;
  m.dilation_deg = psi;
  return m;
}

// Prestwood backfill (paper Table 2): E 0.3 GPa, nu 0.3, phi 37 deg, c 7 kPa, ft 7 kPa, psi 0.
ZoneMaterial prestwood_backfill() { return mc_material(0.3e9, 0.3, 37.0, 7.0e3, 7.0e3, 0.0); }

double n_of(double angle_deg) {
  const double s = std::sin(deg2rad(angle_deg));
  return (1.0 + s) / (1.0 - s);
}

// Sorted principal stresses (s1 <= s2 <= s3, tension positive) of the in-plane pair plus szz.
std::array<double, 3> principal(const Stress2D& s) {
  const double c = 0.5 * (s.xx + s.yy);
  const double r = std::hypot(0.5 * (s.xx - s.yy), s.xy);
  std::array<double, 3> v{c - r, c + r, s.zz};
  std::sort(v.begin(), v.end());
  return v;
}

double effective_tension(const ZoneMaterial& m) {
  return m.friction_deg > 0 ? std::min(m.tension, m.cohesion / std::tan(deg2rad(m.friction_deg))) : m.tension;
}

// Yield functions with "positive = outside" sign (F_s = -f_s of FLAC, F_t = -f_t of FLAC).
double shear_violation(const ZoneMaterial& m, const Stress2D& s) {
  const auto v = principal(s);
  const double nphi = n_of(m.friction_deg);
  return v[2] * nphi - 2.0 * m.cohesion * std::sqrt(nphi) - v[0];
}
double tension_violation(const ZoneMaterial& m, const Stress2D& s) {
  return principal(s)[2] - effective_tension(m);
}

// Elastic strain of a stress change in plane strain (3D isotropic compliance; xy is the tensor component).
std::array<double, 4> elastic_strain(const ZoneMaterial& m, const Stress2D& ds) {
  const double e = m.young, nu = m.poisson;
  return {(ds.xx - nu * (ds.yy + ds.zz)) / e, (ds.yy - nu * (ds.xx + ds.zz)) / e, ds.xy / (2.0 * m.shear()),
          (ds.zz - nu * (ds.xx + ds.yy)) / e};
}

Stress2D minus(const Stress2D& a, const Stress2D& b) { return {a.xx - b.xx, a.yy - b.yy, a.xy - b.xy, a.zz - b.zz}; }

// Mixed control: applies the prescribed increment de_axial to the yy component (or xx if axial_is_x) and
// finds the lateral strain increment that keeps the lateral stress at 'target'. The law is piecewise
// linear in the increment, so secant steps converge in a few iterations to roundoff.
std::uint8_t servo_step(const ZoneMaterial& m, double de_axial, bool axial_is_x, double target, Stress2D& s) {
  auto lateral = [&](const Stress2D& r) { return axial_is_x ? r.yy : r.xx; };
  auto run = [&](double de_lat, Stress2D& out) {
    StrainIncrement de;
    (axial_is_x ? de.xx : de.yy) = de_axial;
    (axial_is_x ? de.yy : de.xx) = de_lat;
    out = s;
    return archdem::zone_law(m, de, out);
  };
  const double p_mod = m.p_modulus(), lam = m.lame();
  double x0 = -(lam * de_axial + (lateral(s) - target)) / p_mod;  // elastic estimate
  Stress2D out;
  std::uint8_t bits = run(x0, out);
  double g0 = lateral(out) - target;
  double x1 = x0 - g0 / p_mod;
  for (int it = 0; it < 60 && std::abs(g0) > 1e-13 * (std::abs(target) + m.cohesion); ++it) {
    bits = run(x1, out);
    const double g1 = lateral(out) - target;
    const double slope = (x1 != x0) ? (g1 - g0) / (x1 - x0) : p_mod;
    x0 = x1;
    g0 = g1;
    x1 = x1 - g1 / (std::abs(slope) > 1e-6 * p_mod ? slope : p_mod);
  }
  bits = run(x0, out);
  s = out;
  return bits;
}

// ---------------------------------------------------------------- elastic

// Closed-form increments take ~10 floating-point operations, each within 0.5 ulp (1.1e-16 relative),
// so 1e-12 relative leaves a wide margin yet catches any wrong coefficient.
constexpr double kClosedFormRel = 1e-12;

TEST(ZoneElastic, UniaxialStrainGivesConstrainedModulusAndKoRatio) {
  const ZoneMaterial m = elastic_material(0.3e9, 0.3);
  Stress2D s;
  const double de = -1e-4;
  EXPECT_EQ(archdem::zone_elastic(m, {de, 0.0, 0.0}, s), archdem::kZoneElastic);
  const double nu = m.poisson;
  const double constrained = m.young * (1 - nu) / ((1 + nu) * (1 - 2 * nu));
  EXPECT_NEAR(s.xx, constrained * de, kClosedFormRel * std::abs(constrained * de));
  EXPECT_NEAR(s.yy / s.xx, nu / (1 - nu), kClosedFormRel);
  EXPECT_NEAR(s.zz / s.xx, nu / (1 - nu), kClosedFormRel);  // z is lateral too: same K0 ratio
  EXPECT_EQ(s.xy, 0.0);
}

TEST(ZoneElastic, PureShearAndSzz) {
  const ZoneMaterial m = elastic_material(2.0e9, 0.2);
  const double g = m.shear();
  Stress2D s{1.0e5, -2.0e5, 3.0e4, -5.0e4};
  const Stress2D s0 = s;
  archdem::zone_elastic(m, {0.0, 0.0, 2e-5}, s);  // tensor shear only
  EXPECT_NEAR(s.xy - s0.xy, 2.0 * g * 2e-5, kClosedFormRel * 2.0 * g * 2e-5);
  EXPECT_EQ(s.xx, s0.xx);
  EXPECT_EQ(s.yy, s0.yy);
  EXPECT_EQ(s.zz, s0.zz);
  // Pure shear by normal strains (dexx = -deyy): no volume change, so szz does not change.
  Stress2D p;
  archdem::zone_elastic(m, {1e-5, -1e-5, 0.0}, p);
  EXPECT_NEAR(p.xx, 2.0 * g * 1e-5, kClosedFormRel * 2.0 * g * 1e-5);
  EXPECT_NEAR(p.yy, -2.0 * g * 1e-5, kClosedFormRel * 2.0 * g * 1e-5);
  EXPECT_NEAR(p.zz, 0.0, kClosedFormRel * 2.0 * g * 1e-5);
  // Plane strain: szz = lambda (dexx + deyy) = nu (dsxx + dsyy).
  Stress2D q;
  archdem::zone_elastic(m, {3e-5, -1e-5, 0.5e-5}, q);
  EXPECT_NEAR(q.zz, m.lame() * 2e-5, kClosedFormRel * std::abs(q.xx));
  EXPECT_NEAR(q.zz, m.poisson * (q.xx + q.yy), kClosedFormRel * std::abs(q.xx));
}

TEST(ZoneElastic, RejectsBadMaterial) {
  Stress2D s;
  EXPECT_THROW(archdem::zone_elastic(elastic_material(-1.0, 0.3), {}, s), archdem::InputError);
  EXPECT_THROW(archdem::zone_elastic(elastic_material(1e9, 0.5), {}, s), archdem::InputError);
  ZoneMaterial bad = prestwood_backfill();
  bad.dilation_deg = 40.0;  // > phi
  EXPECT_THROW(archdem::zone_mohr_coulomb(bad, {}, s), archdem::InputError);
  bad = prestwood_backfill();
  bad.cohesion = -1.0;
  EXPECT_THROW(archdem::zone_mohr_coulomb(bad, {}, s), archdem::InputError);
}

// ---------------------------------------------------------------- Mohr-Coulomb, biaxial compression

struct BiaxialResult {
  double peak_axial = 0;                 // most compressive syy reached
  double first_yield_axial_strain = 0;   // axial strain at the end of the first plastic step
  bool always_admissible = true;
  Stress2D final_state;
};

// Plane-strain biaxial compression at constant confinement p0 (sxx = -p0) from an isotropic state,
// axial (yy) strain driven in steps de_axial < 0.
BiaxialResult biaxial(const ZoneMaterial& m, double p0, double de_axial, int steps) {
  BiaxialResult r;
  Stress2D s{-p0, -p0, 0.0, -p0};
  const double tol = 1e-9 * p0;  // roundoff of the return
  for (int n = 1; n <= steps; ++n) {
    const std::uint8_t bits = servo_step(m, de_axial, false, -p0, s);
    r.peak_axial = std::min(r.peak_axial, s.yy);
    if ((bits & archdem::kZoneShearNow) && r.first_yield_axial_strain == 0) r.first_yield_axial_strain = n * de_axial;
    if (shear_violation(m, s) > tol || tension_violation(m, s) > tol) r.always_admissible = false;
  }
  r.final_state = s;
  return r;
}

TEST(ZoneMohrCoulomb, BiaxialPeakMatchesMohrCoulombStrengthPrestwood) {
  const ZoneMaterial m = prestwood_backfill();
  const double p0 = 50e3;
  const double nphi = n_of(m.friction_deg);
  const double peak = p0 * nphi + 2.0 * m.cohesion * std::sqrt(nphi);  // s1 = s3 N_phi + 2c sqrt(N_phi), compr. +
  const double de = -1e-5;
  const BiaxialResult r = biaxial(m, p0, de, 200);
  // Brief: within 0.5%. The return is exact for the linear surface and the servo holds sxx to 1e-13
  // relative, so the peak is reached to roundoff; 1e-9 relative is still far above roundoff.
  EXPECT_NEAR(-r.peak_axial, peak, 0.005 * peak);
  EXPECT_NEAR(-r.peak_axial, peak, 1e-9 * peak);
  EXPECT_NEAR(-r.final_state.yy, peak, 1e-9 * peak);
  EXPECT_NEAR(r.final_state.xx, -p0, 1e-9 * p0);
  EXPECT_TRUE(r.always_admissible);
  // Yield starts in the step that crosses the elastic limit: axial strain (peak - p0) / E', with
  // E' = E / (1 - nu^2) the plane-strain modulus at constant lateral stress. Resolution: one step.
  const double e_prime = m.young / (1.0 - m.poisson * m.poisson);
  const double yield_strain = -(peak - p0) / e_prime;
  EXPECT_LE(r.first_yield_axial_strain, yield_strain);
  EXPECT_GT(r.first_yield_axial_strain, yield_strain + de);
}

// Plastic strains from a biaxial run with the lateral increment tracked explicitly.
struct PlasticFlow {
  double xx = 0, yy = 0, zz = 0;
  int plastic_steps = 0;
};
PlasticFlow biaxial_flow(const ZoneMaterial& m, double p0, double de_axial, int steps) {
  PlasticFlow f;
  Stress2D s{-p0, -p0, 0.0, -p0};
  for (int n = 0; n < steps; ++n) {
    const Stress2D before = s;
    servo_step(m, de_axial, false, -p0, s);
    const auto de_el = elastic_strain(m, minus(s, before));
    // The lateral total increment the servo applied: found again by bisection on the monotone
    // lateral stress response (exact to 2e-3 / 2^200), so plastic = total - elastic is exact.
    double lo = -1e-3, hi = 1e-3;
    for (int it = 0; it < 200; ++it) {  // bisection on the monotone lateral response
      const double mid = 0.5 * (lo + hi);
      Stress2D t = before;
      archdem::zone_law(m, {mid, de_axial, 0.0}, t);
      (t.xx > -p0 ? hi : lo) = mid;
    }
    const double de_lat = 0.5 * (lo + hi);
    const double pxx = de_lat - de_el[0], pyy = de_axial - de_el[1], pzz = -de_el[3];
    if (std::abs(pyy) > 1e-9 * std::abs(de_axial)) ++f.plastic_steps;
    f.xx += pxx;
    f.yy += pyy;
    f.zz += pzz;
  }
  return f;
}

TEST(ZoneMohrCoulomb, NoPlasticVolumeChangeWithZeroDilation) {
  const PlasticFlow f = biaxial_flow(prestwood_backfill(), 50e3, -1e-5, 150);
  ASSERT_GT(f.plastic_steps, 50);  // the run must actually flow plastically
  // psi = 0: N_psi = 1, plastic volumetric strain exactly zero; the only error is the bisection on
  // the lateral increment (2e-3 / 2^200, nil) and roundoff of C dsigma (~1e-16 of the total strain).
  EXPECT_NEAR(f.xx + f.yy + f.zz, 0.0, 1e-9 * std::abs(f.yy));
  EXPECT_NEAR(f.zz, 0.0, 1e-9 * std::abs(f.yy));  // intermediate stress takes no plastic strain
}

TEST(ZoneMohrCoulomb, DilationMatchesNpsi) {
  const ZoneMaterial m = mc_material(1.0e9, 0.25, 35.0, 20e3, 10e3, 12.0);
  const PlasticFlow f = biaxial_flow(m, 100e3, -2e-5, 150);
  ASSERT_GT(f.plastic_steps, 50);
  // Flow rule g = s3 N_psi - s1: d_ep3 / d_ep1 = -N_psi (xx is s3, yy is s1 here); exact up to roundoff.
  EXPECT_NEAR(-f.xx / f.yy, n_of(m.dilation_deg), 1e-8 * n_of(m.dilation_deg));
  EXPECT_GT(f.xx + f.yy + f.zz, 0.0);  // dilatant
}

TEST(ZoneMohrCoulomb, ElasticUnloadingFromYieldSurfaceIsElastic) {
  const ZoneMaterial m = prestwood_backfill();
  const BiaxialResult r = biaxial(m, 50e3, -1e-5, 120);
  ASSERT_NEAR(shear_violation(m, r.final_state), 0.0, 1e-9 * 50e3);  // starts on the surface
  // Unloading directions: isotropic in-plane compression (F_s falls by (N_phi - 1) 2 (lambda + G) |de|)
  // and axial unloading at constant lateral stress (dexx = -lambda / (lambda + 2G) deyy, deyy > 0).
  const double lateral = -m.lame() / m.p_modulus();
  for (const StrainIncrement de : {StrainIncrement{-1e-6, -1e-6, 0.0}, StrainIncrement{lateral * 3e-6, 3e-6, 0.0}}) {
    Stress2D plastic = r.final_state, elastic = r.final_state;
    EXPECT_EQ(archdem::zone_mohr_coulomb(m, de, plastic), archdem::kZoneElastic);
    archdem::zone_elastic(m, de, elastic);
    // Same formula evaluated in the same order: bitwise equal is expected; 1e-12 relative allows reordering.
    EXPECT_NEAR(plastic.xx, elastic.xx, kClosedFormRel * 300e3);
    EXPECT_NEAR(plastic.yy, elastic.yy, kClosedFormRel * 300e3);
    EXPECT_NEAR(plastic.zz, elastic.zz, kClosedFormRel * 300e3);
    EXPECT_LT(shear_violation(m, plastic), 0.0);  // moved inside
  }
}

// ---------------------------------------------------------------- tension

TEST(ZoneMohrCoulomb, UniaxialTensionStopsAtCutOff) {
  // sigma_t (0.5 MPa) below the Mohr-Coulomb uniaxial tensile strength 2c/sqrt(N_phi) = 1.155 MPa.
  const ZoneMaterial m = mc_material(1.0e9, 0.25, 30.0, 1.0e6, 0.5e6, 0.0);
  Stress2D s;
  std::uint8_t bits = 0;
  double max_sxx = 0;
  for (int n = 0; n < 100; ++n) {
    bits = servo_step(m, 1e-5, true, 0.0, s);  // pull in x, syy held at 0
    max_sxx = std::max(max_sxx, s.xx);
  }
  // Exact return onto sigma_3 = sigma_t: roundoff only, 1e-9 relative.
  EXPECT_NEAR(s.xx, m.tension, 1e-9 * m.tension);
  EXPECT_LE(max_sxx, m.tension * (1 + 1e-9));
  EXPECT_EQ(bits, archdem::kZoneTensionNow);
  EXPECT_NEAR(s.yy, 0.0, 1e-9 * m.tension);
}

TEST(ZoneMohrCoulomb, PrestwoodTensionCutOffUnderBiaxialTension) {
  const ZoneMaterial m = prestwood_backfill();
  Stress2D s;
  std::uint8_t bits = 0;
  for (int n = 0; n < 40; ++n) bits = archdem::zone_mohr_coulomb(m, {1e-6, 1e-6, 0.0}, s);
  EXPECT_EQ(bits, archdem::kZoneTensionNow);
  // Both in-plane stresses on the cut-off (an edge of two tension planes): roundoff, 1e-9 relative.
  EXPECT_NEAR(s.xx, 7e3, 1e-9 * 7e3);
  EXPECT_NEAR(s.yy, 7e3, 1e-9 * 7e3);
  EXPECT_LT(s.zz, 7e3);
}

TEST(ZoneMohrCoulomb, PrestwoodUniaxialTensionFailsInShearJustBelowFt) {
  // For Prestwood, 2c/sqrt(N_phi) = 6.98 kPa < ft = 7 kPa: uniaxial tension reaches the shear surface
  // (with s1 = syy = 0) before the cut-off. This documents that the cut-off is inactive there.
  const ZoneMaterial m = prestwood_backfill();
  Stress2D s;
  std::uint8_t bits = 0;
  for (int n = 0; n < 60; ++n) bits = servo_step(m, 1e-6, true, 0.0, s);
  const double strength = 2.0 * m.cohesion / std::sqrt(n_of(m.friction_deg));
  EXPECT_NEAR(s.xx, strength, 1e-9 * strength);  // exact return: roundoff
  EXPECT_EQ(bits, archdem::kZoneShearNow);
}

TEST(ZoneMohrCoulomb, TensileStrengthCappedAtApex) {
  // ft = 10 MPa is beyond the apex c / tan(phi) = 1.732 MPa, so the cap applies: a hydrostatic tension
  // of 3 MPa returns to the apex, where all three principal stresses equal c / tan(phi).
  const ZoneMaterial m = mc_material(1.0e9, 0.25, 30.0, 1.0e6, 10.0e6, 0.0);
  Stress2D s{3e6, 3e6, 0.0, 3e6};
  const std::uint8_t bits = archdem::zone_mohr_coulomb(m, {}, s);
  const double apex = m.cohesion / std::tan(deg2rad(30.0));
  EXPECT_NE(bits & archdem::kZoneTensionNow, 0);
  EXPECT_NEAR(s.xx, apex, 1e-9 * apex);  // linear solve at the apex: roundoff
  EXPECT_NEAR(s.yy, apex, 1e-9 * apex);
  EXPECT_NEAR(s.zz, apex, 1e-9 * apex);
  EXPECT_NEAR(s.xy, 0.0, 1e-9 * apex);
}

// ---------------------------------------------------------------- general path

struct Lcg {  // deterministic pseudo-random numbers in [-1, 1)
  std::uint64_t state;
  double next() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * (2.0 / 9007199254740992.0) - 1.0;
  }
};

Stress2D rotate(const Stress2D& s, double angle) {
  const double c = std::cos(2 * angle), si = std::sin(2 * angle);
  const double p = 0.5 * (s.xx + s.yy), d = 0.5 * (s.xx - s.yy);
  return {p + d * c - s.xy * si, p - d * c + s.xy * si, d * si + s.xy * c, s.zz};
}
StrainIncrement rotate(const StrainIncrement& e, double angle) {
  const Stress2D r = rotate(Stress2D{e.xx, e.yy, e.xy, 0.0}, angle);
  return {r.xx, r.yy, r.xy};
}

// Deterministic random-ish path: the in-plane mean stress is steered towards a phase target
// (compression, then tension, then mild compression) with noise, and the deviatoric strain increment
// has a slowly wandering direction, so the point reaches the surface, slides, unloads and reloads.
void random_path(const ZoneMaterial& m, double amp, std::uint64_t seed) {
  Lcg rng{seed};
  Stress2D s{-20e3, -30e3, 5e3, -15e3}, s_rot = rotate(s, 0.7);
  int shear = 0, tension = 0, swaps = 0, unload = 0;
  int prev_zz_rank = -1;
  std::uint8_t prev_bits = 0;
  double direction = 0.0;
  const double lg = m.lame() + m.shear();
  for (int n = 0; n < 4000; ++n) {
    // Phase 4 swings the in-plane mean stress quickly with little deviator: szz (which follows only
    // 2 nu of the in-plane mean change) then overtakes the in-plane pair, i.e. the order swaps.
    const bool swing = n >= 3000;
    const double p_target = n < 1000 ? -40e3 : (n < 2000 ? 0.8 * m.tension
                            : (!swing ? -5e3 : -25e3 + 20e3 * (((n / 100) % 2) ? 1.0 : -1.0)));
    const double p_now = 0.5 * (s.xx + s.yy);
    const double de_vol = 0.2 * (p_target - p_now) / lg + 0.3 * amp * rng.next();
    direction += 0.4 * rng.next();
    const double mag = amp * (swing ? 0.05 : 1.0) * (0.5 + 0.5 * rng.next());
    const StrainIncrement de{0.5 * de_vol + mag * std::cos(direction), 0.5 * de_vol - mag * std::cos(direction),
                             mag * std::sin(direction)};
    Stress2D trial = s;
    archdem::zone_elastic(m, de, trial);
    const std::uint8_t bits = archdem::zone_mohr_coulomb(m, de, s);
    const double scale = std::max({std::abs(s.xx), std::abs(s.yy), std::abs(s.zz), m.cohesion});
    // Roundoff of the return (a few operations on stresses of size 'scale', times N_phi): 1e-9 relative.
    const double tol = 1e-9 * scale;
    ASSERT_LE(shear_violation(m, s), tol) << "step " << n;
    ASSERT_LE(tension_violation(m, s), tol) << "step " << n;
    if (bits == archdem::kZoneElastic) {
      ASSERT_NEAR(s.xx, trial.xx, kClosedFormRel * scale);
      ASSERT_NEAR(s.yy, trial.yy, kClosedFormRel * scale);
      ASSERT_NEAR(s.xy, trial.xy, kClosedFormRel * scale);
      ASSERT_NEAR(s.zz, trial.zz, kClosedFormRel * scale);
      if (prev_bits != archdem::kZoneElastic) ++unload;
    } else {
      // A plastic step ends on the surface, and keeps the in-plane principal axes of the trial:
      // (sxx - syy, 2 sxy) stays parallel (or anti-parallel, if the pair swapped) to the trial's.
      ASSERT_GE(std::max(shear_violation(m, s), tension_violation(m, s)), -tol) << "step " << n;
      const double cross = (s.xx - s.yy) * (2 * trial.xy) - (2 * s.xy) * (trial.xx - trial.yy);
      const double norm = std::hypot(s.xx - s.yy, 2 * s.xy) * std::hypot(trial.xx - trial.yy, 2 * trial.xy);
      ASSERT_LE(std::abs(cross), 1e-9 * norm + tol * tol) << "step " << n;
    }
    prev_bits = bits;
    shear += (bits & archdem::kZoneShearNow) != 0;
    tension += (bits & archdem::kZoneTensionNow) != 0;
    // Objectivity: the same step in a frame rotated by 0.7 rad gives the rotated stresses.
    archdem::zone_mohr_coulomb(m, rotate(de, 0.7), s_rot);
    const Stress2D back = rotate(s_rot, -0.7);
    // Roundoff of two rotations and one return: 1e-9 relative (resynchronised every step below).
    ASSERT_NEAR(back.xx, s.xx, 1e-9 * scale) << "step " << n;
    ASSERT_NEAR(back.yy, s.yy, 1e-9 * scale) << "step " << n;
    ASSERT_NEAR(back.xy, s.xy, 1e-9 * scale) << "step " << n;
    ASSERT_NEAR(back.zz, s.zz, 1e-9 * scale) << "step " << n;
    s_rot = rotate(s, 0.7);
    // Count steps where szz changes rank within the principal triple (the in-plane pair order swaps
    // relative to szz), so the test proves it exercised that case.
    const double c = 0.5 * (s.xx + s.yy), r = std::hypot(0.5 * (s.xx - s.yy), s.xy);
    const int zz_rank = s.zz < c - r ? 0 : (s.zz > c + r ? 2 : 1);
    if (prev_zz_rank >= 0 && zz_rank != prev_zz_rank) ++swaps;
    prev_zz_rank = zz_rank;
  }
  // The path must exercise what it claims to test (otherwise the test could not fail).
  EXPECT_GT(shear, 100);
  EXPECT_GT(tension, 10);
  EXPECT_GT(unload, 10);
  EXPECT_GT(swaps, 2);
  std::printf("random path: %d shear, %d tension, %d unloading, %d szz rank changes\n", shear, tension, unload,
              swaps);
}

TEST(ZoneMohrCoulomb, InPlaneShearWithSzzMajorCrossesOrderAndStaysAdmissible) {
  // szz starts as the major (least compressive) principal stress; in-plane shear makes the surface
  // active on the (in-plane minor, szz) pair; the flow then lowers szz until it is no longer the
  // major alone (plane strain allows no steady plastic ezz), so the order of b and szz changes.
  const ZoneMaterial m = prestwood_backfill();
  Stress2D s{-100e3, -100e3, 0.0, -20e3};
  const double tol = 1e-9 * 100e3;  // roundoff of the return, as in the random path
  bool was_major = true;
  int yielded = 0;
  for (int n = 0; n < 400; ++n) {
    const std::uint8_t bits = archdem::zone_mohr_coulomb(m, {0.0, 0.0, 2e-6}, s);
    yielded += bits != 0;
    ASSERT_LE(shear_violation(m, s), tol) << "step " << n;
    ASSERT_LE(tension_violation(m, s), tol) << "step " << n;
    ASSERT_NEAR(s.xx, s.yy, tol);  // principal axes at 45 degrees are kept
    const double b = 0.5 * (s.xx + s.yy) + std::abs(s.xy);
    if (n == 0) ASSERT_GT(s.zz, b);
    was_major = was_major && s.zz > b + tol;
  }
  EXPECT_GT(yielded, 100);
  EXPECT_FALSE(was_major);
  const double b = 0.5 * (s.xx + s.yy) + std::abs(s.xy);
  EXPECT_LE(s.zz, b + tol);
}

TEST(ZoneMohrCoulomb, RandomPathStaysAdmissiblePrestwood) { random_path(prestwood_backfill(), 2e-5, 12345); }

TEST(ZoneMohrCoulomb, RandomPathStaysAdmissibleDilatant) {
  random_path(mc_material(0.5e9, 0.2, 30.0, 10e3, 5e3, 10.0), 2e-5, 987654321);
}

}  // namespace
