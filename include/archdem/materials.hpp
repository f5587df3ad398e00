#pragma once
#include <cmath>
#include <cstdint>

namespace archdem {

enum class ZoneLaw : std::uint8_t { Elastic = 0, MohrCoulomb = 1 };

// Material of the zones (constant-strain triangles) of a block. SI units.
struct ZoneMaterial {
  ZoneLaw law = ZoneLaw::Elastic;
  double density = 0.0;        // kg/m^3
  double young = 0.0;          // Pa
  double poisson = 0.0;        // -
  // Mohr–Coulomb only:
  double friction_deg = 0.0;   // phi, degrees
  double cohesion = 0.0;       // c, Pa
  double tension = 0.0;        // tensile strength (cut-off), Pa (>= 0)
  double dilation_deg = 0.0;   // psi, degrees

  double bulk() const { return young / (3.0 * (1.0 - 2.0 * poisson)); }
  double shear() const { return young / (2.0 * (1.0 + poisson)); }
  double lame() const { return young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson)); }
  double p_modulus() const { return bulk() + 4.0 / 3.0 * shear(); }  // lambda + 2G
};

// Coulomb-slip joint law of a point contact (paper eqs 3-5). Stiffnesses are stress per displacement.
struct JointMaterial {
  double kn = 0.0;              // normal stiffness, Pa/m
  double ks = 0.0;              // shear stiffness, Pa/m
  double friction_deg = 0.0;    // phi, degrees
  double cohesion = 0.0;        // c, Pa
  double tension = 0.0;         // f_t, Pa
  double dilation_deg = 0.0;    // psi, degrees (0 in the paper)
  // After the first tensile or shear failure, the contact keeps only these (paper 2.2, Fig 3c):
  double friction_res_deg = 0.0;  // phi_res, degrees
  double cohesion_res = 0.0;      // c_res, Pa
  double tension_res = 0.0;       // f_t,res, Pa
};

constexpr double kPi = 3.14159265358979323846;
inline double deg2rad(double d) { return d * kPi / 180.0; }

}  // namespace archdem
