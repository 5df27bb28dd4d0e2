#pragma once
/// \file contact/laws/hertz_mindlin.hpp
/// HertzMindlin<Dim>: the nonlinear elastic contact of two spheres (LIGGGHTS's default model,
/// `hertz` with `tangential_history`), the second model of the ContactLaw concept. Identical
/// materials on both sides (particles, walls and block faces of one modulus):
///   E* = E / (2 (1 − ν²)),  G* = E / (4 (2 − ν)(1 + ν)),  R* = r_i r_j / (r_i + r_j) (r_i on a flat),
///   normal   f_n = (4/3) E* √R* δ^{3/2}          (tangent stiffness S_n = 2 E* √(R* δ)),
///   dashpot  f_d = −2 √(5/6) β √(S_n m*) v_n,    β = ln e / √(ln² e + π²) (e the restitution),
///   shear    incremental f_t ← (S_t / S_t,last) f_t − S_t v_t Δt,  S_t = 8 G* √(R* δ), |f_t| ≤ μ f_n
/// (the shear force is rescaled with the stiffness so that it keeps its elastic displacement, as
/// LIGGGHTS keeps the tangential displacement). The total normal force never pulls; no bonds, no
/// tangential dashpot, no rolling resistance. In 2D the disks meet as spheres of the same radius
/// (as LIGGGHTS's 2D mode): the thickness does not enter the force.
///
/// Closed forms of an undamped head-on impact at speed v (docs/concepts/contact_law.md):
///   δ_max = (15 m* v² / (16 E* √R*))^{2/5},  t_c = (4/5) B(2/5, 1/2) δ_max / v = 2.9432 δ_max / v.
///
/// Energy. The normal spring's energy is the work its forces did in the integrator (each pass's
/// force over the velocity step it drives, with the mean of the relative velocities of that step
/// — how the ledger's kinetic energy changes), so the ledger balances to round-off through a
/// collision; what it still holds when the bodies part (the scheme's own small error) is booked
/// with the dashpot's work. The shear spring holds ½ |f_t|² / S_t; slip is booked by the trapezoid rule.
///
/// The stable step. The stiffness grows with the overlap, so the law gives the detector its
/// tangent springs at the deepest overlap of an impact at `characteristic_velocity` (the fastest
/// approach the scene expects): the automatic step then resolves such a collision with the
/// detector's steps per collision, and a faster one with fewer ((v_c / v)^{1/5} as many).
#include "femdem/contact/concepts.hpp"
#include "femdem/core/error.hpp"
#include "femdem/core/parameters.hpp"
#include "femdem/material/elastic_parameters.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace femdem::contact {

/// The deepest overlap and the duration of an undamped Hertzian impact (head on, speed v).
struct HertzImpact {
  Real max_overlap = 0;
  Real duration = 0;
};
/// e_star: the effective modulus E*; reduced_radius: R*; effective_mass: m*; speed: the approach.
[[nodiscard]] inline HertzImpact hertz_impact(Real e_star, Real reduced_radius, Real effective_mass, Real speed) {
  HertzImpact h;
  h.max_overlap = std::pow(15 * effective_mass * speed * speed / (16 * e_star * std::sqrt(reduced_radius)), 0.4);
  const Real beta = std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);  // B(2/5, 1/2)
  h.duration = speed > 0 ? 0.8 * beta * h.max_overlap / speed : infinity;
  return h;
}

template <int Dim>
class HertzMindlin {
 public:
  struct Parameters {
    Real young_modulus = 0;            ///< Pa, of the particles (and of what they touch)
    Real poisson_ratio = 0.25;
    Real restitution = 1;              ///< coefficient of restitution e ∈ (0, 1] (1: no dashpot)
    Real friction_angle = 0;           ///< degrees
    Real characteristic_velocity = 1;  ///< m/s: the impact speed the stable step resolves
  };

  /// The library's history and what this law adds: the last pass's shear stiffness and the
  /// normal spring's force, power and work (its energy as the integrator stored it).
  struct History : ContactHistory<Dim> {
    Real shear_stiffness = 0;  ///< S_t of the last pass
    Vec<Dim> spring_force = Vec<Dim>::Zero();
    Real spring_power = 0;  ///< spring_force · the relative velocity of the last pass
    Real spring_work = 0;   ///< done on the normal spring since the contact began
  };

  /// Its keys (core/parameters.hpp): what a [contact] table of this law would give.
  static constexpr auto parameter_keys() {
    using K = ParameterKey<Parameters>;
    using P = Parameters;
    return std::array{
        K::number("young_modulus", &P::young_modulus, required, solid_modulus, "give the particles' Young's modulus in Pa, e.g. 7e10"),
        K::number("poisson_ratio", &P::poisson_ratio, optional_key, poisson_ratio_range, "give a Poisson's ratio in (-1, 0.5)"),
        K::number("restitution", &P::restitution, optional_key, {0, 1, true, false, {}},
                  "give a coefficient of restitution in (0, 1] (1: no damping)"),
        K::number("friction_angle", &P::friction_angle, optional_key, from_below(0, 90), "give the friction angle in degrees"),
        K::number("characteristic_velocity", &P::characteristic_velocity, optional_key, {0, 1e5, true, false, {}},
                  "give the fastest impact speed the scene expects, in m/s (the stable step resolves it)")};
  }
  /// Throws ParameterError for a value outside its key's range.
  static void validate(const Parameters& p) { check_parameter_ranges(p, parameter_keys(), "contact law"); }

  HertzMindlin() = default;
  explicit HertzMindlin(const Parameters& p) : parameters_(p) {
    validate(p);
    const Real nu = p.poisson_ratio;
    e_star_ = p.young_modulus / (2 * (1 - nu * nu));
    g_star_ = p.young_modulus / (4 * (2 - nu) * (1 + nu));
    const Real log_e = std::log(p.restitution);
    beta_ = log_e / std::sqrt(log_e * log_e + std::numbers::pi * std::numbers::pi);
    mu_ = std::tan(p.friction_angle * std::numbers::pi / 180);
  }

  [[nodiscard]] const Parameters& parameters() const { return parameters_; }
  [[nodiscard]] Real effective_modulus() const { return e_star_; }
  [[nodiscard]] Real effective_shear_modulus() const { return g_star_; }
  [[nodiscard]] bool bonds_initial_contacts() const { return false; }

  /// The tangent springs at the deepest overlap of an impact at the characteristic velocity.
  [[nodiscard]] SpringStiffness stiffness(const ContactGeometry<Dim>& g) const {
    const Real rs = g.reduced_radius();
    SpringStiffness s;
    s.damping_ratio = std::sqrt(5.0 / 6.0) * -beta_;
    if (!(rs > 0) || !(g.effective_mass > 0)) return s;
    const Real a = std::sqrt(rs * hertz_impact(e_star_, rs, g.effective_mass, parameters_.characteristic_velocity).max_overlap);
    s.normal = 2 * e_star_ * a;
    s.shear = 8 * g_star_ * a;
    return s;
  }
  /// (8/15) E* √R* δ^{5/2}: the normal spring's energy at overlap δ.
  [[nodiscard]] Real normal_spring_energy(const ContactGeometry<Dim>& g, Real overlap) const {
    return overlap > 0 ? 8.0 / 15.0 * e_star_ * std::sqrt(g.reduced_radius()) * std::pow(overlap, 2.5) : 0;
  }
  /// ½ |f_t|² / S_t of the last pass: released as slip when a contact vanishes.
  [[nodiscard]] Real shear_spring_energy(const History& h, const ContactGeometry<Dim>&) const {
    return h.shear_stiffness > 0 ? 0.5 * h.shear_force.squaredNorm() / h.shear_stiffness : 0;
  }

  [[nodiscard]] ContactResponse<Dim> force(const ContactKinematics<Dim>& k, History& h) const {
    ContactResponse<Dim> r;
    const Real vn = k.relative_velocity.dot(k.normal);
    // the last pass's forces did their work over the step just taken (the mean velocity of it)
    r.damping_dissipation = -0.5 * k.dt_velocity * (h.dashpot_power + h.dashpot_force.dot(k.relative_velocity));
    h.spring_work -= 0.5 * k.dt_velocity * (h.spring_power + h.spring_force.dot(k.relative_velocity));
    const Vec<Dim> ft_before = h.shear_force;
    if (k.overlap <= 0) {  // apart: the springs release (shear as slip, the normal one's rest as damping)
      r.slip_dissipation = h.shear_stiffness > 0 ? 0.5 * ft_before.squaredNorm() / h.shear_stiffness : 0;
      r.damping_dissipation += h.spring_work;
      h = {};
      r.separated = true;
      return r;
    }
    const Real rs = k.reduced_radius();
    // a contact found already overlapping (present at the start) holds its overlap's energy; one
    // that begins on this step's motion holds nothing yet (its force acts from this pass on)
    if (!h.touching && k.overlap + k.dt * vn > 0) h.spring_work = normal_spring_energy(k.geometry(), k.overlap);
    const Real a = std::sqrt(rs * k.overlap);
    const Real sn = 2 * e_star_ * a, st = 8 * g_star_ * a;
    const Real spring = 2.0 / 3.0 * sn * k.overlap;
    const Real gamma = -2 * std::sqrt(5.0 / 6.0) * beta_ * std::sqrt(sn * k.effective_mass);
    const Real fn = std::max<Real>(spring - gamma * vn, 0);
    // the shear spring keeps its elastic displacement as its stiffness changes, then moves
    Vec<Dim> ft = h.shear_stiffness > 0 ? Vec<Dim>(ft_before * (st / h.shear_stiffness)) : Vec<Dim>(ft_before);
    const Vec<Dim> vt = k.relative_velocity - vn * k.normal;
    ft -= st * k.dt * vt;
    const Real limit = mu_ * fn;
    if (const Real ft2 = ft.squaredNorm(); ft2 > limit * limit) {
      const Real ft_norm = std::sqrt(ft2);
      const Real slip = (ft_norm - limit) / st;
      r.slip_dissipation = 0.5 * (std::min(ft_before.norm(), ft_norm) + limit) * slip;
      ft *= limit / ft_norm;  // ft_norm > limit ≥ 0
    }
    h.shear_force = ft;
    h.shear_stiffness = st;
    const Real dashpot = fn - spring;
    h.dashpot_force = dashpot * k.normal;
    h.dashpot_power = dashpot * vn;
    h.spring_force = spring * k.normal;
    h.spring_power = spring * vn;
    h.normal_velocity = vn;
    h.normal_force = fn;
    h.overlap = k.overlap;
    h.touching = true;
    if (k.with_stored_energy) r.stored_energy = h.spring_work + 0.5 * ft.dot(ft_before) / st;
    r.force = fn * k.normal + ft;
    return r;
  }

 private:
  Parameters parameters_{};
  Real e_star_ = 0, g_star_ = 0, beta_ = 0, mu_ = 0;
};

}  // namespace femdem::contact
