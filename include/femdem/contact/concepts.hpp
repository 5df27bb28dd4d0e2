#pragma once
/// \file contact/concepts.hpp
/// The ContactLaw concept: what the Simulator's contact slot requires. A law is a small value
/// type; the detector calls it once per contact per step, statically dispatched.
///
///     struct MyLaw {
///       using History = MyHistory;                     // optional: derived from ContactHistory<Dim>
///       ContactResponse<Dim> force(const ContactKinematics<Dim>&, History&) const;
///       SpringStiffness stiffness(const ContactGeometry<Dim>&) const;  // the stable step's springs
///       bool bonds_initial_contacts() const;          // contacts present at the start bond
///     };
///
/// `stiffness(Real area)` is accepted in place of the geometry overload (a law whose springs are
/// a stiffness per area). Models: LinearSpringMohrCoulomb (contact/laws/linear_spring_mohr_coulomb.hpp),
/// HertzMindlin (contact/laws/hertz_mindlin.hpp). See docs/concepts/contact_law.md for the
/// contract (signs, energy terms).
#include "femdem/contact/kinematics.hpp"

#include <concepts>
#include <type_traits>

namespace femdem::contact {

/// Normal and tangential springs of a contact, N/m (stable-step estimate).
struct SpringStiffness {
  Real normal = 0;
  Real shear = 0;
  Real damping_ratio = 0;  ///< of a normal dashpot (it lowers the stable step: (√(1 + ζ²) − ζ))
};

namespace detail {
template <class L, int Dim>
struct history_of {
  using type = ContactHistory<Dim>;
};
template <class L, int Dim>
  requires requires { typename L::History; }
struct history_of<L, Dim> {
  using type = typename L::History;
};
}  // namespace detail

/// The history a law keeps per contact: its `History`, or ContactHistory<Dim>.
template <class L, int Dim>
using history_t = typename detail::history_of<L, Dim>::type;

/// A law's history: the library's fields (it rotates the shear force, sets the bond, resets it to
/// `{}`) and plain bytes (checkpoints copy it: no pointers, containers or virtual members).
template <class H, int Dim>
concept ContactHistoryType = std::derived_from<H, ContactHistory<Dim>> && std::is_trivially_destructible_v<H> &&
                             !std::is_polymorphic_v<H> && std::default_initializable<H> && std::copyable<H>;

template <class L, int Dim>
concept StiffnessOfGeometry = requires(const L& law, const ContactGeometry<Dim>& g) {
  { law.stiffness(g) } -> std::same_as<SpringStiffness>;
};
template <class L>
concept StiffnessOfArea = requires(const L& law, Real area) {
  { law.stiffness(area) } -> std::same_as<SpringStiffness>;
};

template <class L, int Dim>
concept ContactLaw = ContactHistoryType<history_t<L, Dim>, Dim> &&
                     requires(const L& law, const ContactKinematics<Dim>& k, history_t<L, Dim>& h) {
                       { law.force(k, h) } -> std::same_as<ContactResponse<Dim>>;
                       { law.bonds_initial_contacts() } -> std::convertible_to<bool>;
                     } && (StiffnessOfGeometry<L, Dim> || StiffnessOfArea<L>);

namespace detail {
// a member of that name exists (a single, non-template one): then it has another signature
template <class L>
concept has_force_member = requires { &L::force; };
template <class L>
concept has_stiffness_member = requires { &L::stiffness; };
template <class L>
concept has_bonds_member = requires { &L::bonds_initial_contacts; };
}  // namespace detail

/// Checks a contact slot once, with one readable message naming what is missing or wrong (the
/// Simulator's and the detector's static_assert).
template <class L, int Dim>
constexpr bool check_contact_law() {
  constexpr bool ok = ContactLaw<L, Dim>;
  if constexpr (ok) {
    return true;
  } else if constexpr (!ContactHistoryType<history_t<L, Dim>, Dim>) {
    static_assert(ok, "femdem::contact::ContactLaw: the contact law must model femdem::contact::ContactLaw<Dim>: "
                      "its History must derive from femdem::contact::ContactHistory<Dim>, be plain data (trivially "
                      "destructible, not polymorphic) and default-constructible (see contact/concepts.hpp)");
  } else if constexpr (!requires(const L& law, const ContactKinematics<Dim>& k, history_t<L, Dim>& h) {
                         { law.force(k, h) } -> std::same_as<ContactResponse<Dim>>;
                       }) {
    if constexpr (detail::has_force_member<L>)
      static_assert(ok, "femdem::contact::ContactLaw: the contact law must model femdem::contact::ContactLaw<Dim>: "
                            "its `force` has the wrong signature; it must be ContactResponse<Dim> "
                            "force(const ContactKinematics<Dim>&, History&) const (History: the law's, or "
                            "ContactHistory<Dim>)");
    else
      static_assert(ok, "femdem::contact::ContactLaw: the contact law must model femdem::contact::ContactLaw<Dim>: "
                            "it lacks `ContactResponse<Dim> force(const ContactKinematics<Dim>&, History&) const`");
  } else if constexpr (!(StiffnessOfGeometry<L, Dim> || StiffnessOfArea<L>)) {
    if constexpr (detail::has_stiffness_member<L>)
      static_assert(ok, "femdem::contact::ContactLaw: the contact law must model femdem::contact::ContactLaw<Dim>: "
                            "its `stiffness` has the wrong signature; it must be SpringStiffness "
                            "stiffness(const ContactGeometry<Dim>&) const (or stiffness(Real area) const)");
    else
      static_assert(ok, "femdem::contact::ContactLaw: the contact law must model femdem::contact::ContactLaw<Dim>: "
                            "it lacks `SpringStiffness stiffness(const ContactGeometry<Dim>&) const` (the stable "
                            "step needs its springs)");
  } else {
    if constexpr (detail::has_bonds_member<L>)
      static_assert(ok, "femdem::contact::ContactLaw: the contact law must model femdem::contact::ContactLaw<Dim>: "
                            "its `bonds_initial_contacts` has the wrong signature; it must be bool "
                            "bonds_initial_contacts() const");
    else
      static_assert(ok, "femdem::contact::ContactLaw: the contact law must model femdem::contact::ContactLaw<Dim>: "
                            "it lacks `bool bonds_initial_contacts() const`");
  }
  return ok;
}

/// The law's springs for a contact of this geometry (either overload of stiffness()).
template <int Dim, class Law>
[[nodiscard, gnu::always_inline]] inline SpringStiffness spring_stiffness(const Law& law, const ContactGeometry<Dim>& g) {
  if constexpr (StiffnessOfGeometry<Law, Dim>) return law.stiffness(g);
  else return law.stiffness(g.area);
}

/// The fraction of critical damping of the law's normal dashpot (the stable step's factor).
template <int Dim, class Law>
[[nodiscard]] Real dashpot_damping_ratio(const Law& law) {
  ContactGeometry<Dim> unit;
  unit.area = unit.radius = unit.effective_mass = 1;
  return spring_stiffness<Dim>(law, unit).damping_ratio;
}

/// The energy in a contact's shear spring (½ |f_t|² / k_s, or the law's
/// `shear_spring_energy(history, geometry)`): what is booked as slip work when a contact vanishes
/// and its spring relaxes by sliding.
template <int Dim, class Law, class History>
[[nodiscard]] Real shear_spring_energy(const Law& law, const History& h, const ContactGeometry<Dim>& g) {
  if constexpr (requires { { law.shear_spring_energy(h, g) } -> std::convertible_to<Real>; }) {
    return law.shear_spring_energy(h, g);
  } else {
    const Real ks = spring_stiffness<Dim>(law, g).shear;
    return ks > 0 ? 0.5 * h.shear_force.squaredNorm() / ks : 0;
  }
}

/// The energy in a contact's normal spring at overlap δ (½ k δ², or the law's
/// `normal_spring_energy(geometry, overlap)`).
template <int Dim, class Law>
[[nodiscard]] Real normal_spring_energy(const Law& law, const ContactGeometry<Dim>& g, Real overlap) {
  if constexpr (requires { { law.normal_spring_energy(g, overlap) } -> std::convertible_to<Real>; })
    return law.normal_spring_energy(g, overlap);
  else return 0.5 * spring_stiffness<Dim>(law, g).normal * overlap * overlap;
}

}  // namespace femdem::contact
