#pragma once
/// \file material/concepts.hpp
/// The Material concept: what the element kernel asks of a constitutive model.
/// See docs/concepts/material.md for the contract, the models, and how to write a new one.
#include "femdem/core/sym_tensor.hpp"
#include "femdem/core/types.hpp"

#include <array>
#include <concepts>
#include <span>
#include <string_view>
#include <type_traits>
#include <utility>

namespace femdem {

/// What a material may know of the point it starts at: the characteristic length h of its
/// element (the edge of a reference-shaped element of the same area/volume: √(2A) for a
/// triangle, √A for a quadrilateral, ∛(6V) for a tetrahedron, ∛V for a hexahedron), for size-
/// dependent laws such as crack-band regularisation; and the index of its element, from which a
/// heterogeneous material draws the element's properties (core/random.hpp: the same realisation
/// for any thread count).
struct PointInfo {
  Real size = 0;
  Index element = 0;
};

/// Isotropic elastic constants; every material provides them (time step, plane stress, output).
struct ElasticModuli {
  Real bulk = 0;   ///< K
  Real shear = 0;  ///< G
  [[nodiscard]] constexpr Real lame() const { return bulk - 2 * shear / 3; }      ///< λ
  [[nodiscard]] constexpr Real p_wave() const { return bulk + 4 * shear / 3; }    ///< λ + 2G
  [[nodiscard]] constexpr Real young() const { return 9 * bulk * shear / (3 * bulk + shear); }
  [[nodiscard]] constexpr Real poisson() const {
    return (3 * bulk - 2 * shear) / (2 * (3 * bulk + shear));
  }
  static constexpr ElasticModuli from_young_poisson(Real E, Real nu) {
    return {E / (3 * (1 - 2 * nu)), E / (2 * (1 + nu))};
  }
};

/// A constitutive model at one integration point, used as a value (its parameters) plus a
/// per-point State that the library stores for it (struct-of-arrays, one State per point).
///
/// update() receives the stress already rotated to the end of the step (objective update) and
/// the strain increment Δε of the step (tensor components, Voigt order); it adds the stress
/// increment, updates the state, and returns the plastic work dissipated per unit volume.
template <class M, int Dim>
concept Material = requires(const M& m, typename M::State& state, Voigt<Dim>& stress,
                            const Voigt<Dim>& dstrain, int k) {
  typename M::State;
  requires std::is_trivially_copyable_v<typename M::State>;
  { M::is_elastic } -> std::convertible_to<bool>;
  { M::state_field_names } -> std::convertible_to<std::span<const std::string_view>>;
  { m.density() } -> std::convertible_to<Real>;
  { m.elastic_moduli() } -> std::same_as<ElasticModuli>;
  { m.initial_state(PointInfo{}) } -> std::same_as<typename M::State>;
  { m.update(stress, dstrain, state) } -> std::convertible_to<Real>;
  { m.strain_energy_density(stress, state) } -> std::convertible_to<Real>;
  { m.state_field(state, k) } -> std::convertible_to<Real>;
  { m.reached_limit(std::as_const(state)) } -> std::convertible_to<bool>;
};

/// The material slot of a Simulator without elements (particles only: ParticleSimulator<Dim,
/// Law> in particle_simulator.hpp): a model of Material that no element ever uses; a Simulator
/// of it refuses a mesh with elements and has no set_material().
struct NoMaterial {
  struct State {};
  static constexpr bool is_elastic = true;
  static constexpr std::array<std::string_view, 0> state_field_names{};
  [[nodiscard]] Real density() const { return 1; }
  [[nodiscard]] ElasticModuli elastic_moduli() const { return {1, 1}; }
  [[nodiscard]] State initial_state(const PointInfo&) const { return {}; }
  template <int N>
  Real update(VoigtN<N>&, const VoigtN<N>&, State&) const { return 0; }
  template <int N>
  [[nodiscard]] Real strain_energy_density(const VoigtN<N>&, const State&) const { return 0; }
  [[nodiscard]] Real state_field(const State&, int) const { return 0; }
  [[nodiscard]] bool reached_limit(const State&) const { return false; }
};

namespace detail {
template <class>
inline constexpr bool always_false = false;

/// Stands in for a material that failed check_material(), so that the class using it compiles
/// on and the user sees the one message of the check, not a cascade.
using StandInMaterial = NoMaterial;
}  // namespace detail

/// Checks M against Material<M, Dim> one requirement at a time, so that a type that misses a
/// member is rejected with one message naming that member. Used by Simulator.
template <class M, int Dim>
consteval bool check_material() {
  using V = Voigt<Dim>;
  if constexpr (!requires { typename M::State; }) {
    static_assert(detail::always_false<M>,
                  "femdem::Material: the material has no nested type `State` (its per-point "
                  "state; write `struct State {};` if it needs none). See docs/concepts/material.md");
  } else if constexpr (!std::is_trivially_copyable_v<typename M::State>) {
    static_assert(detail::always_false<M>,
                  "femdem::Material: `State` must be trivially copyable (plain numbers, no "
                  "pointers or containers). See docs/concepts/material.md");
  } else if constexpr (!requires { { M::is_elastic } -> std::convertible_to<bool>; }) {
    static_assert(detail::always_false<M>,
                  "femdem::Material: the material lacks `static constexpr bool is_elastic` "
                  "(true: no plastic work, no failure). See docs/concepts/material.md");
  } else if constexpr (!requires { { M::state_field_names } -> std::convertible_to<std::span<const std::string_view>>; }) {
    static_assert(detail::always_false<M>,
                  "femdem::Material: the material lacks `static constexpr std::array<std::string_view, "
                  "N> state_field_names` (the output names of its state). See docs/concepts/material.md");
  } else if constexpr (!requires(const M& m) { { m.density() } -> std::convertible_to<Real>; }) {
    if constexpr (requires { &M::density; })
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material's `density` has the wrong signature; it must be `Real density() const`. See "
                  "docs/concepts/material.md");
    else
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material lacks `Real density() const`. See "
                  "docs/concepts/material.md");
  } else if constexpr (!requires(const M& m) { { m.elastic_moduli() } -> std::same_as<ElasticModuli>; }) {
    if constexpr (requires { &M::elastic_moduli; })
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material's `elastic_moduli` has the wrong signature; it must be `ElasticModuli elastic_moduli() const` "
                  "(used by the stable time step). See docs/concepts/material.md");
    else
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material lacks `ElasticModuli elastic_moduli() const` "
                  "(used by the stable time step). See docs/concepts/material.md");
  } else if constexpr (!requires(const M& m) { { m.initial_state(PointInfo{}) } -> std::same_as<typename M::State>; }) {
    if constexpr (requires { &M::initial_state; })
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material's `initial_state` has the wrong signature; it must be `State initial_state(const PointInfo&) const`. See "
                  "docs/concepts/material.md");
    else
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material lacks `State initial_state(const PointInfo&) const`. See "
                  "docs/concepts/material.md");
  } else if constexpr (!requires(const M& m, typename M::State& s, V& sig, const V& de) {
                         { m.update(sig, de, s) } -> std::convertible_to<Real>; }) {
    if constexpr (requires { &M::update; })
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material's `update` has the wrong signature; it must be `Real update(Voigt<Dim>& stress, const "
                  "Voigt<Dim>& dstrain, State&) const` (returns the plastic work per unit "
                  "volume). See docs/concepts/material.md");
    else
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material lacks `Real update(Voigt<Dim>& stress, const "
                  "Voigt<Dim>& dstrain, State&) const` (returns the plastic work per unit "
                  "volume). See docs/concepts/material.md");
  } else if constexpr (!requires(const M& m, const typename M::State& s, const V& sig) {
                         { m.strain_energy_density(sig, s) } -> std::convertible_to<Real>; }) {
    if constexpr (requires { &M::strain_energy_density; })
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material's `strain_energy_density` has the wrong signature; it must be `Real strain_energy_density(const "
                  "Voigt<Dim>& stress, const State&) const`. See docs/concepts/material.md");
    else
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material lacks `Real strain_energy_density(const "
                  "Voigt<Dim>& stress, const State&) const`. See docs/concepts/material.md");
  } else if constexpr (!requires(const M& m, const typename M::State& s) {
                         { m.state_field(s, 0) } -> std::convertible_to<Real>; }) {
    if constexpr (requires { &M::state_field; })
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material's `state_field` has the wrong signature; it must be `Real state_field(const State&, int k) "
                  "const` (value of state_field_names[k]). See docs/concepts/material.md");
    else
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material lacks `Real state_field(const State&, int k) "
                  "const` (value of state_field_names[k]). See docs/concepts/material.md");
  } else if constexpr (!requires(const M& m, const typename M::State& s) { { m.reached_limit(s) } -> std::convertible_to<bool>; }) {
    if constexpr (requires { &M::reached_limit; })
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material's `reached_limit` has the wrong signature; it must be `bool reached_limit(const State&) const` (true once "
                  "the point reached its failure limit: the conversion trigger). See docs/concepts/material.md");
    else
      static_assert(detail::always_false<M>,
                  "femdem::Material: the material lacks `bool reached_limit(const State&) const` (true once "
                  "the point reached its failure limit: the conversion trigger). See docs/concepts/material.md");
  } else {
    static_assert(Material<M, Dim>);
    return true;
  }
  return false;
}

}  // namespace femdem
