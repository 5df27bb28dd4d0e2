#pragma once
/// \file contact/laws/linear_spring_mohr_coulomb.hpp
/// The seed's contact law, composed of three parts that each do one thing:
///  - LinearNormalSpring:  f_n = k_n A δ (δ the overlap; a bonded contact also pulls, δ < 0);
///  - NormalDashpot:       f_d = −2ζ √(k_n A m_eff) v_n, ζ a fraction of critical, at the mid-step
///                         velocity (implicit in the pair) and over the part of the step the bodies
///                         touch; the total normal force is clipped at zero (no pull) unless
///                         may_pull is set;
///  - CoulombShearSpring:  incremental f_t ← f_t − k_s A v_t Δt, limited by μ f_n + c A.
/// A bond (cohesion c, tensile strength T, both per area) holds until f_n < −T A or the shear
/// limit is exceeded; then it is gone for good and the contact is frictional.
#include "femdem/contact/concepts.hpp"
#include "femdem/contact/laws/linear_spring_parameters.hpp"
#include "femdem/core/error.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace femdem::contact {

struct LinearNormalSpring {
  Real stiffness_per_area = 0;  ///< Pa/m
  [[nodiscard]] Real stiffness(Real area) const { return stiffness_per_area * area; }
};

/// The normal dashpot, integrated to second order in the step so that a collision's restitution
/// converges fast (docs/validation.md: within 1 % of the closed form at ~10–30 steps per contact):
///  - at the velocity of the step's middle, implicitly for the pair: with the spring force f_s,
///    v_n the relative normal velocity of the half step before and a the relative acceleration
///    the other forces give (gravity, other contacts: the last step's change of v_n less what
///    this contact's own force of then explains), the pair's update gives
///    v_n + ½Δt ((f_s + f_d)/m + a), and f_d = −c φ (v_n + ½Δt (f_s/m + a)) / (1 + ½ c φ Δt / m) —
///    the mid-point rule of the ViscousDamping of the nodes, unconditionally stable in c and zero
///    at rest. An explicit dashpot (f_d = −c v_n) lags half a step: its restitution error is
///    first order in Δt;
///  - over the part of the force's step window [t − Δt/2, t + Δt/2] in which the bodies touch,
///    φ ∈ [½, 3/2]: the dashpot force jumps to c v when they meet, and without φ the phase of
///    that jump in the step makes a first-order error too. A new contact (approaching, overlap δ)
///    has touched for s = δ / (|v_n| Δt) steps, one about to end (separating, s < 1) touches
///    for s more: φ = ½ + s, which also takes in the window of the neighbour pass that sees no
///    overlap. Elsewhere φ = 1.
struct NormalDashpot {
  Real damping_ratio = 0;  ///< fraction of critical damping of the contact's normal oscillator
  bool may_pull = false;   ///< let the dashpot make the total normal force tensile (unbonded)
  [[nodiscard]] Real coefficient(Real stiffness, Real effective_mass) const {
    return damping_ratio > 0 ? 2 * damping_ratio * std::sqrt(stiffness * effective_mass) : 0;
  }
  /// The dashpot's normal force (positive pushes the bodies apart): c, the spring force f_s, the
  /// overlap δ, the relative normal velocity v_n (positive separating), the relative normal
  /// acceleration of the other forces a, the effective mass m, the step Δt; new: the contact's
  /// first pass.
  [[nodiscard]] static Real force(Real c, Real spring, Real overlap, Real vn, Real other_acceleration, Real m, Real dt,
                                  bool new_contact) {
    if (c == 0) return 0;
    Real phi = 1;
    if (dt > 0 && vn != 0 && overlap > 0) {
      const Real s = overlap / (std::abs(vn) * dt);
      if ((new_contact && vn < 0) || (vn > 0 && s < 1)) phi = 0.5 + std::min<Real>(s, 1);
    }
    const Real h = 0.5 * dt;
    return -c * phi * (vn + h * (spring / m + other_acceleration)) / (1 + c * phi * h / m);
  }
};

struct CoulombShearSpring {
  Real stiffness_per_area = 0;   ///< Pa/m
  Real friction_coefficient = 0; ///< μ = tan φ
  [[nodiscard]] Real stiffness(Real area) const { return stiffness_per_area * area; }
};

/// The coefficient of restitution of a binary collision under the linear spring and dashpot of
/// ratio ζ, in closed form. The clipped law (the total normal force never pulls, the default):
/// the bodies part when k δ + c δ̇ reaches zero, at ω_d t = θ = π − atan2(2ζ√(1−ζ²), 1 − 2ζ²),
/// and e = exp(−ζθ/√(1−ζ²)) (ζ sin θ / √(1−ζ²) − cos θ). Larger than the pulling dashpot's
/// exp(−ζπ/√(1−ζ²)) (dashpot_may_pull: they part when δ reaches zero).
[[nodiscard]] inline Real dashpot_restitution(Real zeta, bool may_pull = false) {
  const Real root = std::sqrt(1 - zeta * zeta);
  if (may_pull) return std::exp(-zeta * std::numbers::pi / root);
  const Real theta = std::numbers::pi - std::atan2(2 * zeta * root, 1 - 2 * zeta * zeta);
  return std::exp(-zeta * theta / root) * (zeta * std::sin(theta) / root - std::cos(theta));
}

template <int Dim>
class LinearSpringMohrCoulomb {
 public:
  using Parameters = LinearSpringParameters;
  static constexpr auto parameter_keys() { return linear_spring_parameter_keys(); }
  static void validate(const Parameters& p) { validate_linear_spring(p); }

  LinearSpringMohrCoulomb() = default;
  /// Throws ParameterError for a value outside its key's range.
  explicit LinearSpringMohrCoulomb(const Parameters& p) : parameters_(p) {
    validate(p);
    normal_ = {p.normal_stiffness};
    dashpot_ = {p.damping_ratio, p.dashpot_may_pull};
    shear_ = {p.shear_stiffness, std::tan(p.friction_angle * std::numbers::pi / 180)};
  }

  [[nodiscard]] const Parameters& parameters() const { return parameters_; }
  [[nodiscard]] SpringStiffness stiffness(Real area) const {
    return {normal_.stiffness(area), shear_.stiffness(area), dashpot_.damping_ratio};
  }
  [[nodiscard]] bool bonds_initial_contacts() const {
    return parameters_.cohesion > 0 || parameters_.tensile_strength > 0;
  }

  // inlined into the detector's pair loop (a call per contact costs as much as the law)
  [[nodiscard, gnu::always_inline]] ContactResponse<Dim> force(const ContactKinematics<Dim>& k, ContactHistory<Dim>& h) const {
    ContactResponse<Dim> r;
    const Real kn = normal_.stiffness(k.area), ks = shear_.stiffness(k.area);
    const Real vn = k.relative_velocity.dot(k.normal);
    const Real spring = kn * k.overlap;
    // the last pass's dashpot force did its work over the step just taken, with the mean of the
    // relative velocities of that pass and this one: booked exactly as the integrator did it
    // (without a dashpot its force is zero: nothing to read)
    if (dashpot_.damping_ratio > 0)
      r.damping_dissipation = -0.5 * k.dt_velocity * (h.dashpot_power + h.dashpot_force.dot(k.relative_velocity));
    if (!h.touching) {
      // a contact that begins: its spring acts from this pass on, so it holds nothing yet — the
      // half-step measure starts from the gap one step before (by this step's motion). One found
      // already overlapping (present at the start, found again after a pass without it) holds
      // its overlap's energy.
      h.overlap = k.overlap + k.dt * vn;
      h.entry_energy = 0.5 * kn * std::min<Real>(h.overlap, 0) * k.overlap;
    }
    // the normal spring's energy at the half step (exact for central differences on a fixed normal)
    const Real normal_energy = 0.5 * kn * h.overlap * k.overlap - h.entry_energy;
    h.overlap = k.overlap;
    // the shear trial, from the history already on this step's tangent plane
    const Vec<Dim> vt = k.relative_velocity - vn * k.normal;
    const Vec<Dim> ft_before = h.shear_force;
    Vec<Dim> ft = ft_before - ks * k.dt * vt;
    Real dashpot_part = 0;
    if (dashpot_.damping_ratio > 0) {  // (without a dashpot: no square root, no divisions)
      // what the other forces did to v_n over that step (the change of v_n less this contact's own share)
      const Real other = h.touching && k.dt_velocity > 0
                             ? (vn - h.normal_velocity) / k.dt_velocity - h.normal_force / k.effective_mass
                             : 0;
      dashpot_part = NormalDashpot::force(dashpot_.coefficient(kn, k.effective_mass), spring, k.overlap, vn, other,
                                          k.effective_mass, k.dt, !h.touching);
    }
    Real fn = spring + dashpot_part;
    if (h.bonded) {
      const bool tension_fails = fn < -parameters_.tensile_strength * k.area;
      const bool shear_fails = ft.norm() > shear_.friction_coefficient * std::max<Real>(fn, 0) + parameters_.cohesion * k.area;
      if (tension_fails || shear_fails) h.bonded = false;
    }
    if (!h.bonded) {
      if (k.overlap <= 0) {
        // apart: no force. The shear spring's energy is released by slip; what the normal spring
        // still holds (its discrete work from the step it began to the one it ended, small when
        // collisions are resolved; a broken bond's stretch) is dissipated with the dashpot's.
        r.slip_dissipation = ks > 0 ? 0.5 * ft_before.squaredNorm() / ks : 0;
        r.damping_dissipation += normal_energy;
        h = {};
        r.separated = true;
        return r;
      }
      if (!dashpot_.may_pull) fn = std::max<Real>(fn, 0);
    }
    // Slip is booked with the trapezoid rule (the shear force before and after the slip on the
    // step's motion): booking with one end only leaves a first-order error that adds up.
    const Real limit = shear_.friction_coefficient * std::max<Real>(fn, 0) + (h.bonded ? parameters_.cohesion * k.area : 0);
    if (const Real ft2 = ft.squaredNorm(); ft2 > limit * limit) {  // slips (one square root, then)
      const Real ft_norm = std::sqrt(ft2);
      const Real slip = ks > 0 ? (ft_norm - limit) / ks : 0;
      r.slip_dissipation = 0.5 * (std::min(ft_before.norm(), ft_norm) + limit) * slip;
      ft *= limit / ft_norm;
    }
    h.shear_force = ft;
    const Real dashpot = fn - spring;  // the dashpot's part of the normal force, the clip's included
    h.dashpot_force = dashpot * k.normal;
    h.dashpot_power = dashpot * vn;
    h.normal_velocity = vn;
    h.normal_force = fn;
    h.touching = true;
    // both springs at the half step, as the ledger's kinetic energy (½ k δ δ_last; ½ f_t · f_t,last / k_s)
    if (k.with_stored_energy) r.stored_energy = normal_energy + (ks > 0 ? 0.5 * ft.dot(ft_before) / ks : 0);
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
