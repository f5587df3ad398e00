// Mohr–Coulomb with tension cut-off and non-associated shear flow, plane strain, after the
// Mohr–Coulomb model of the Itasca FLAC theory manual (Constitutive Models). Derivation, equations and
// the one extension to FLAC (completion of edge/corner returns) are in docs/theory-zone-laws.md, section 2.
//
// Sign convention: tension positive (as FLAC). Principal stresses s1 <= s2 <= s3, so s1 is the most
// compressive. Yield functions are written here so that a positive value means "outside":
//   F_s = s3 N_phi - 2 c sqrt(N_phi) - s1     (= -f_s of FLAC)
//   F_t = s3 - sigma_t                         (= -f_t of FLAC)
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "archdem/model.hpp"
#include "archdem/types.hpp"
#include "archdem/zone_law.hpp"
#include "physics/mohr_coulomb_trial.hpp"

namespace archdem {

namespace detail {

void check_mohr_coulomb_material(const ZoneMaterial& m) {
  if (!(m.young > 0.0) || !std::isfinite(m.young))
    throw InputError("zone material (Mohr-Coulomb): Young's modulus must be finite and > 0, got " +
                     std::to_string(m.young));
  if (!(m.poisson > -1.0 && m.poisson < 0.5))
    throw InputError("zone material (Mohr-Coulomb): Poisson's ratio must be in (-1, 0.5), got " +
                     std::to_string(m.poisson));
  if (!(m.friction_deg >= 0.0 && m.friction_deg < 90.0))
    throw InputError("zone material (Mohr-Coulomb): friction angle must be in [0, 90) degrees, got " +
                     std::to_string(m.friction_deg));
  if (!(m.cohesion >= 0.0) || !std::isfinite(m.cohesion))
    throw InputError("zone material (Mohr-Coulomb): cohesion must be finite and >= 0, got " +
                     std::to_string(m.cohesion));
  if (!(m.tension >= 0.0) || !std::isfinite(m.tension))
    throw InputError("zone material (Mohr-Coulomb): tensile strength must be finite and >= 0, got " +
                     std::to_string(m.tension));
  // psi > phi would dilate more than the associated (normality) rule: physically unsupported.
  if (!(m.dilation_deg >= 0.0 && m.dilation_deg <= m.friction_deg))
    throw InputError("zone material (Mohr-Coulomb): dilation angle must be in [0, friction angle], got " +
                     std::to_string(m.dilation_deg));
}

}  // namespace detail

namespace {

using Vec3 = std::array<double, 3>;

// One plane of the yield surface in principal space, by stress identity (not by sorted position):
// F(v) = dot(normal, v) - offset, plastic potential gradient flow (both constant: the planes are linear).
struct Plane {
  Vec3 normal{};
  double offset = 0.0;
  Vec3 flow{};
  bool tension = false;
};

// Planes 0..5: shear with identity i the minor (most compressive) and j the major stress;
// planes 6..8: tension cut-off on identity i.
constexpr int kNumPlanes = 9;
constexpr int kShearPair[6][2] = {{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}};

int shear_plane_id(int minor, int major) {
  for (int p = 0; p < 6; ++p)
    if (kShearPair[p][0] == minor && kShearPair[p][1] == major) return p;
  return -1;  // unreachable for minor != major
}

using MohrCoulombConstants = ZoneLawConstants;

Plane make_plane(int id, const MohrCoulombConstants& k) {
  Plane p;
  if (id < 6) {
    const int minor = kShearPair[id][0], major = kShearPair[id][1];
    p.normal[major] = k.n_phi;
    p.normal[minor] = -1.0;
    p.offset = k.two_c_sqrt_nphi;
    p.flow[major] = k.n_psi;
    p.flow[minor] = -1.0;
  } else {
    p.normal[id - 6] = 1.0;
    p.offset = k.sigma_t;
    p.flow[id - 6] = 1.0;
    p.tension = true;
  }
  return p;
}

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

double plane_value(const Plane& p, const Vec3& v) { return dot(p.normal, v) - p.offset; }

// Elastic stiffness times a principal strain vector: D g = alpha2 (g1 + g2 + g3) + (alpha1 - alpha2) g_k.
Vec3 stiffness_times(const MohrCoulombConstants& k, const Vec3& g) {
  const double sum = g[0] + g[1] + g[2];
  Vec3 r;
  for (int i = 0; i < 3; ++i) r[i] = k.alpha2 * sum + (k.alpha1 - k.alpha2) * g[i];
  return r;
}

// Solves the n x n (n <= 3) system a x = b by Gaussian elimination with partial pivoting.
// Returns false when the system is (numerically) singular: linearly dependent active planes.
bool solve_small(int n, double a[3][3], double b[3], double x[3]) {
  for (int col = 0; col < n; ++col) {
    int piv = col;
    for (int r = col + 1; r < n; ++r)
      if (std::abs(a[r][col]) > std::abs(a[piv][col])) piv = r;
    double scale = 0.0;
    for (int r = 0; r < n; ++r) scale = std::max(scale, std::abs(a[r][col]));
    if (!(std::abs(a[piv][col]) > 1e-12 * scale)) return false;
    if (piv != col) {
      for (int c = 0; c < n; ++c) std::swap(a[piv][c], a[col][c]);
      std::swap(b[piv], b[col]);
    }
    for (int r = col + 1; r < n; ++r) {
      const double f = a[r][col] / a[col][col];
      for (int c = col; c < n; ++c) a[r][c] -= f * a[col][c];
      b[r] -= f * b[col];
    }
  }
  for (int r = n - 1; r >= 0; --r) {
    double sum = b[r];
    for (int c = r + 1; c < n; ++c) sum -= a[r][c] * x[c];
    x[r] = sum / a[r][r];
  }
  return true;
}

// Plastic correction of the trial principal stresses v_trial onto the active planes (Koiter's rule):
// v = v_trial - sum_j lambda_j D flow_j with F_i(v) = 0 for every active plane i.
// Returns false if the active planes are dependent; on success writes v and lambda.
bool return_to_planes(const MohrCoulombConstants& k, const Vec3& v_trial, const int* active, int n,
                      Vec3& v, double lambda[3]) {
  if (n < 1 || n > 3) return false;  // never: at most three planes meet (and the compiler can see it)
  Plane planes[3];
  Vec3 d_flow[3];
  for (int j = 0; j < n; ++j) {
    planes[j] = make_plane(active[j], k);
    d_flow[j] = stiffness_times(k, planes[j].flow);
  }
  double h[3][3], f[3];
  for (int i = 0; i < n; ++i) {
    f[i] = plane_value(planes[i], v_trial);
    for (int j = 0; j < n; ++j) h[i][j] = dot(planes[i].normal, d_flow[j]);
  }
  if (!solve_small(n, h, f, lambda)) return false;
  v = v_trial;
  for (int j = 0; j < n; ++j)
    for (int c = 0; c < 3; ++c) v[c] -= lambda[j] * d_flow[j][c];
  return true;
}

}  // namespace

namespace detail {

void mohr_coulomb_constants(const ZoneMaterial& m, ZoneLawConstants& k) {
  const double bulk = m.bulk(), shear = m.shear();
  k.alpha1 = bulk + 4.0 / 3.0 * shear;
  k.alpha2 = bulk - 2.0 / 3.0 * shear;
  k.two_shear = 2.0 * shear;
  const double sin_phi = std::sin(deg2rad(m.friction_deg));
  const double sin_psi = std::sin(deg2rad(m.dilation_deg));
  k.n_phi = (1.0 + sin_phi) / (1.0 - sin_phi);
  k.n_psi = (1.0 + sin_psi) / (1.0 - sin_psi);
  k.two_c_sqrt_nphi = 2.0 * m.cohesion * std::sqrt(k.n_phi);
  k.sigma_t = m.tension;
  // The tension cut-off cannot lie beyond the apex of the shear pyramid (FLAC: sigma_t_max = c / tan phi).
  if (m.friction_deg > 0.0) k.sigma_t = std::min(k.sigma_t, m.cohesion / std::tan(deg2rad(m.friction_deg)));
  k.alpha_p = std::sqrt(1.0 + k.n_phi * k.n_phi) + k.n_phi;
  k.sigma_p = k.sigma_t * k.n_phi - k.two_c_sqrt_nphi;
  k.cohesion = m.cohesion;
}

}  // namespace detail

std::uint8_t zone_mohr_coulomb(const ZoneMaterial& m, const StrainIncrement& de, Stress2D& s) {
  detail::check_mohr_coulomb_material(m);
  ZoneLawConstants k;
  k.law = ZoneLaw::MohrCoulomb;
  detail::mohr_coulomb_constants(m, k);
  return detail::mohr_coulomb_update(k, de, s);
}

namespace detail {

std::uint8_t mohr_coulomb_return(const ZoneLawConstants& k, const MohrCoulombTrial& tr, Stress2D& s) {
  const Stress2D& t = tr.t;
  const double half_diff = tr.half_diff, radius = tr.radius;
  const Vec3& v_trial = tr.v;
  const int i1 = tr.i1, i3 = tr.i3;
  const double s1 = v_trial[i1], s3 = v_trial[i3];

  // Direction of the major in-plane stress b (any, if radius = 0), for rotating back; only here, past
  // the elastic exit, because its two divisions cost as much as the rest of an elastic zone.
  double cos2 = 1.0, sin2 = 0.0;
  if (radius > 0.0) {
    cos2 = half_diff / radius;
    sin2 = t.xy / radius;
  }

  // 4. FLAC corner function: h <= 0 shear return, h > 0 tension return (h = 0 bisects the outward
  //    normals of the two surfaces at their intersection (sigma_p, sigma_t) in the (s1, s3) plane).
  const double h = s3 - k.sigma_t + k.alpha_p * (s1 - k.sigma_p);
  int active[3];
  int n_active = 1;
  active[0] = h <= 0.0 ? shear_plane_id(i1, i3) : 6 + i3;
  double lambda[3] = {0, 0, 0};
  Vec3 v = v_trial;
  return_to_planes(k, v_trial, active, n_active, v, lambda);  // one plane: H > 0 always (theory doc)

  // 5. Completion (extension to FLAC, see docs): if the single return left another plane violated
  //    (an edge of the pyramid, where the sorted order changes, or the shear/tension corner outside
  //    FLAC's h split), add the most violated plane and solve the active planes together.
  double scale = std::max({std::abs(v_trial[0]), std::abs(v_trial[1]), std::abs(v_trial[2]),
                           k.cohesion, k.sigma_t});
  const double tol = 1e-12 * scale * (1.0 + k.n_phi);  // roundoff level of F
  for (int iter = 0; iter < 8; ++iter) {
    int worst = -1;
    double worst_value = tol;
    for (int p = 0; p < kNumPlanes; ++p) {
      bool is_active = false;
      for (int j = 0; j < n_active; ++j) is_active |= (active[j] == p);
      if (is_active) continue;
      const double value = plane_value(make_plane(p, k), v);
      if (value > worst_value) {
        worst_value = value;
        worst = p;
      }
    }
    if (worst < 0 || n_active == 3) break;
    int trial_active[3] = {active[0], active[1], active[2]};
    trial_active[n_active] = worst;
    Vec3 v_new;
    double lambda_new[3] = {0, 0, 0};
    if (!return_to_planes(k, v_trial, trial_active, n_active + 1, v_new, lambda_new)) break;
    // Drop planes whose multiplier came out negative (they would unload), then re-solve.
    int kept[3], n_kept = 0;
    for (int j = 0; j <= n_active; ++j)
      if (lambda_new[j] >= 0.0) kept[n_kept++] = trial_active[j];
    if (n_kept == 0) break;
    if (n_kept != n_active + 1) {
      if (!return_to_planes(k, v_trial, kept, n_kept, v_new, lambda_new)) break;
    }
    n_active = n_kept;
    for (int j = 0; j < 3; ++j) active[j] = j < n_kept ? kept[j] : -1;
    for (int j = 0; j < 3; ++j) lambda[j] = j < n_kept ? lambda_new[j] : 0.0;
    v = v_new;
  }

  // 6. Back to xx, yy, xy with the trial principal directions kept; identities (not sorted order)
  //    carry the corrections, so a swap of the in-plane pair against szz needs no special case.
  const double new_centre = 0.5 * (v[0] + v[1]);
  const double new_half_diff = 0.5 * (v[1] - v[0]);  // signed: may change sign if a and b swap
  s.xx = new_centre + new_half_diff * cos2;
  s.yy = new_centre - new_half_diff * cos2;
  s.xy = new_half_diff * sin2;
  s.zz = v[2];

  std::uint8_t bits = kZoneElastic;
  for (int j = 0; j < n_active; ++j) {
    if (lambda[j] <= 0.0) continue;
    bits |= active[j] >= 6 ? kZoneTensionNow : kZoneShearNow;
  }
  return bits;
}

}  // namespace detail

}  // namespace archdem
