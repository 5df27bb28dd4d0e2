#pragma once
/// \file time/damping.hpp
/// Damping policies applied per degree of freedom inside the central-difference update.
///
/// Each policy turns (v^{n-½}, unbalanced force F, 1/m, m, Δt) into v^{n+½} and the damping
/// force it applied. `free` is 1 for a free dof and 0 for a constrained one (1/m = 0): a
/// constrained dof gets no damping force. See docs/concepts/damping.md.
#include "femdem/core/types.hpp"

#include <cmath>
#include <concepts>
#include <type_traits>
#include <variant>

namespace femdem {

namespace detail_damping {
template <class>
inline constexpr bool always_false = false;
}

struct DampedUpdate {
  Real velocity;  ///< v^{n+½}
  Real force;     ///< the damping force applied over the step (its work is dissipated energy)
};

/// update(): the damped velocity update of one dof. time_step_factor(): the factor (≤ 1) by
/// which the damping lowers the critical step of central differences (multiplies the bound).
template <class D>
concept Damping = requires(const D& d, Real v, Real F, Real inv_m, Real m, Real dt) {
  { d.update(v, F, inv_m, m, dt) } -> std::same_as<DampedUpdate>;
  { d.time_step_factor() } -> std::convertible_to<Real>;
};

/// No damping: v^{n+½} = v^{n-½} + Δt F / m.
struct NoDamping {
  [[nodiscard]] DampedUpdate update(Real v, Real F, Real inv_m, Real, Real dt) const {
    return {v + dt * F * inv_m, 0};
  }
  [[nodiscard]] Real time_step_factor() const { return 1; }
};

/// Whether a policy can apply a force (and so dissipate): the updates skip summing the work of
/// NoDamping's zero force.
template <class D>
inline constexpr bool dissipates = !std::same_as<D, NoDamping>;

/// Cundall's local (non-viscous) damping: F_d = −α |F| sign(v^{n-½}). Frequency independent,
/// for quasi-static runs (α ≈ 0.8); it does not damp steady motion (rigid-body drift).
///
/// It lowers the critical step: in the highest mode the velocity and the force have opposite
/// signs at every step, so the damping adds α|F| to the restoring force — an effective
/// stiffness (1 + α) k — and Δt_crit falls by 1 / sqrt(1 + α) (0.745 for α = 0.8).
struct LocalDamping {
  Real alpha = 0.8;
  [[nodiscard]] DampedUpdate update(Real v, Real F, Real inv_m, Real m, Real dt) const {
    const Real fd = v == 0 ? Real(0) : -alpha * std::abs(F) * std::copysign(Real(1), v) * (m * inv_m);
    return {v + dt * (F + fd) * inv_m, fd};
  }
  [[nodiscard]] Real time_step_factor() const { return 1 / std::sqrt(1 + alpha); }
};

/// Mass-proportional viscous damping F_d = −c m v^n, integrated with v^n = ½(v^{n-½} + v^{n+½})
/// (unconditionally stable in c; the dissipated power c m (v^n)² is exact). c = 2 ζ ω damps a
/// mode of angular frequency ω at the fraction ζ of critical.
struct ViscousDamping {
  Real coefficient = 0;  ///< c, in 1/s
  [[nodiscard]] DampedUpdate update(Real v, Real F, Real inv_m, Real m, Real dt) const {
    const Real h = 0.5 * coefficient * dt * (m * inv_m);
    const Real v_new = ((1 - h) * v + dt * F * inv_m) / (1 + h);
    return {v_new, -coefficient * m * (m * inv_m) * 0.5 * (v + v_new)};
  }
  /// The mid-point integration of the dashpot leaves the critical step unchanged.
  [[nodiscard]] Real time_step_factor() const { return 1; }
};

static_assert(Damping<NoDamping> && Damping<LocalDamping> && Damping<ViscousDamping>);

/// The damping slot's default: any of the shipped models, chosen at run time (the choice is
/// resolved once per step, outside the node loop).
using ShippedDamping = std::variant<NoDamping, LocalDamping, ViscousDamping>;

template <class T>
inline constexpr bool is_shipped_damping = std::is_same_v<T, ShippedDamping>;

/// Checks D against the Damping concept with one readable message (used by Simulator).
template <class D>
consteval bool check_damping() {
  if constexpr (is_shipped_damping<D>) {
    return true;
  } else if constexpr (!requires(const D& d, Real v, Real F, Real inv_m, Real m, Real dt) { d.update(v, F, inv_m, m, dt); }) {
    if constexpr (requires { &D::update; })
      static_assert(detail_damping::always_false<D>,
                    "femdem::Damping: the damping model's `update` has the wrong signature; it must be `DampedUpdate "
                    "update(Real v, Real F, Real inverse_mass, Real mass, Real dt) const`. See docs/concepts/damping.md");
    else
      static_assert(detail_damping::always_false<D>,
                    "femdem::Damping: the damping model lacks `DampedUpdate update(Real v, Real F, Real "
                    "inverse_mass, Real mass, Real dt) const`. See docs/concepts/damping.md");
    return false;
  } else if constexpr (!requires(const D& d) { { d.time_step_factor() } -> std::convertible_to<Real>; }) {
    if constexpr (requires { &D::time_step_factor; })
      static_assert(detail_damping::always_false<D>,
                    "femdem::Damping: the damping model's `time_step_factor` has the wrong signature; it must be "
                    "`Real time_step_factor() const`. See docs/concepts/damping.md");
    else
      static_assert(detail_damping::always_false<D>,
                    "femdem::Damping: the damping model lacks `Real time_step_factor() const` (how much it "
                    "lowers the critical step; 1 when it does not). See docs/concepts/damping.md");
    return false;
  } else if constexpr (!Damping<D>) {
    static_assert(detail_damping::always_false<D>,
                  "femdem::Damping: `update(v, F, inverse_mass, mass, dt)` must return femdem::DampedUpdate "
                  "{velocity, force}. See docs/concepts/damping.md");
    return false;
  } else {
    return true;
  }
}

}  // namespace femdem
