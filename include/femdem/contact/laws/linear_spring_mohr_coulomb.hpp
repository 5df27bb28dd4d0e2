#pragma once
/// \file contact/laws/linear_spring_mohr_coulomb.hpp
/// The seed's contact law, composed of three parts that each do one thing:
///  - LinearNormalSpring:  f_n = k_n A δ (δ the overlap; a bonded contact also pulls, δ < 0);
///  - NormalDashpot:       f_d = −2ζ √(k_n A m_eff) v_n, ζ a fraction of critical; the total
///                         normal force is clipped at zero (no pull) unless may_pull is set;
///  - CoulombShearSpring:  incremental f_t ← f_t − k_s A v_t Δt, limited by μ f_n + c A.
/// A bond (cohesion c, tensile strength T, both per area) holds until f_n < −T A or the shear
/// limit is exceeded; then it is gone for good and the contact is frictional.
#include "femdem/contact/concepts.hpp"
#include "femdem/core/error.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace femdem::contact {

struct LinearNormalSpring {
  Real stiffness_per_area = 0;  ///< Pa/m
  [[nodiscard]] Real stiffness(Real area) const { return stiffness_per_area * area; }
};

struct NormalDashpot {
  Real damping_ratio = 0;  ///< fraction of critical damping of the contact's normal oscillator
  bool may_pull = false;   ///< let the dashpot make the total normal force tensile (unbonded)
  [[nodiscard]] Real coefficient(Real stiffness, Real effective_mass) const {
    return damping_ratio > 0 ? 2 * damping_ratio * std::sqrt(stiffness * effective_mass) : 0;
  }
};

struct CoulombShearSpring {
  Real stiffness_per_area = 0;   ///< Pa/m
  Real friction_coefficient = 0; ///< μ = tan φ
  [[nodiscard]] Real stiffness(Real area) const { return stiffness_per_area * area; }
};

template <int Dim>
class LinearSpringMohrCoulomb {
 public:
  struct Parameters {
    Real normal_stiffness = 0;  ///< Pa/m (force per overlap per contact area)
    Real shear_stiffness = 0;   ///< Pa/m
    Real friction_angle = 0;    ///< degrees
    Real cohesion = 0;          ///< Pa, of a bonded contact
    Real tensile_strength = 0;  ///< Pa, of a bonded contact
    Real damping_ratio = 0;     ///< normal dashpot, fraction of critical
    bool dashpot_may_pull = false;
  };

  LinearSpringMohrCoulomb() = default;
  explicit LinearSpringMohrCoulomb(const Parameters& p) : parameters_(p) {
    auto bad = [](const char* what, Real v, const char* fix) {
      throw InputError("contact law", fmt::format("{} = {} is out of range", what, v), fix);
    };
    if (!(p.normal_stiffness > 0) || !std::isfinite(p.normal_stiffness))
      bad("normal_stiffness", p.normal_stiffness, "give the normal stiffness per contact area in Pa/m, e.g. 2e9");
    if (!(p.shear_stiffness >= 0) || !std::isfinite(p.shear_stiffness))
      bad("shear_stiffness", p.shear_stiffness, "give the shear stiffness per contact area in Pa/m (0 = frictionless)");
    if (!(p.friction_angle >= 0 && p.friction_angle < 90))
      bad("friction_angle", p.friction_angle, "give the contact friction angle in degrees, in [0, 90)");
    if (!(p.cohesion >= 0) || !std::isfinite(p.cohesion)) bad("cohesion", p.cohesion, "give it in Pa (0 = none)");
    if (!(p.tensile_strength >= 0) || !std::isfinite(p.tensile_strength))
      bad("tensile_strength", p.tensile_strength, "give it in Pa (0 = none)");
    if (!(p.damping_ratio >= 0 && p.damping_ratio < 1))
      bad("damping_ratio", p.damping_ratio, "give a fraction of critical damping in [0, 1)");
    normal_ = {p.normal_stiffness};
    dashpot_ = {p.damping_ratio, p.dashpot_may_pull};
    shear_ = {p.shear_stiffness, std::tan(p.friction_angle * std::numbers::pi / 180)};
  }

  [[nodiscard]] const Parameters& parameters() const { return parameters_; }
  [[nodiscard]] SpringStiffness stiffness(Real area) const { return {normal_.stiffness(area), shear_.stiffness(area)}; }
  [[nodiscard]] bool bonds_initial_contacts() const {
    return parameters_.cohesion > 0 || parameters_.tensile_strength > 0;
  }

  // inlined into the detector's pair loop (a call per contact costs as much as the law)
  [[nodiscard, gnu::always_inline]] ContactResponse<Dim> force(const ContactKinematics<Dim>& k, ContactHistory<Dim>& h) const {
    ContactResponse<Dim> r;
    const Real kn = normal_.stiffness(k.area), ks = shear_.stiffness(k.area);
    const Real vn = k.relative_velocity.dot(k.normal);
    const Real spring = kn * k.overlap;
    Real fn = spring - dashpot_.coefficient(kn, k.effective_mass) * vn;
    // the shear trial, from the history already on this step's tangent plane
    const Vec<Dim> vt = k.relative_velocity - vn * k.normal;
    Vec<Dim> ft = h.shear_force - ks * k.dt * vt;
    if (h.bonded) {
      const bool tension_fails = fn < -parameters_.tensile_strength * k.area;
      const bool shear_fails = ft.norm() > shear_.friction_coefficient * std::max<Real>(fn, 0) + parameters_.cohesion * k.area;
      if (tension_fails || shear_fails) h.bonded = false;
    }
    // Dissipation over the step is booked with the trapezoid rule (the forces of the last step
    // and of this one on the step's motion): the forces act at whole steps, the motion between
    // them, and booking with one end only leaves a first-order error that adds up over impacts.
    const Real dashpot_before = h.dashpot_force;
    auto shear_before = [&h] { return h.shear_force.norm(); };  // only when slipping or separating
    if (!h.bonded) {
      if (k.overlap <= 0) {  // apart: no force; the shear spring's energy is released by slip
        r.damping_dissipation = -0.5 * dashpot_before * vn * k.dt;
        r.slip_dissipation = ks > 0 ? 0.5 * h.shear_force.squaredNorm() / ks : 0;
        h.shear_force.setZero();
        h.dashpot_force = 0;
        r.separated = true;
        return r;
      }
      if (!dashpot_.may_pull) fn = std::max<Real>(fn, 0);
    }
    const Real limit = shear_.friction_coefficient * std::max<Real>(fn, 0) + (h.bonded ? parameters_.cohesion * k.area : 0);
    if (const Real ft2 = ft.squaredNorm(); ft2 > limit * limit) {  // slips (one square root, then)
      const Real ft_norm = std::sqrt(ft2);
      const Real slip = ks > 0 ? (ft_norm - limit) / ks : 0;
      r.slip_dissipation = 0.5 * (std::min(shear_before(), ft_norm) + limit) * slip;
      ft *= limit / ft_norm;
    }
    h.shear_force = ft;
    const Real dashpot = fn - spring;
    r.damping_dissipation = -0.5 * (dashpot_before + dashpot) * vn * k.dt;
    h.dashpot_force = dashpot;
    if (k.with_stored_energy) r.stored_energy = 0.5 * spring * k.overlap + (ks > 0 ? 0.5 * ft.squaredNorm() / ks : 0);
    r.force = fn * k.normal + ft;
    return r;
  }

 private:
  Parameters parameters_{};
  LinearNormalSpring normal_{};
  NormalDashpot dashpot_{};
  CoulombShearSpring shear_{};
};

}  // namespace femdem::contact
