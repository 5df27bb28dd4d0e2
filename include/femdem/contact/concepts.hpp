#pragma once
/// \file contact/concepts.hpp
/// The ContactLaw concept: what the Simulator's contact slot requires. A law is a small value
/// type; the detector calls it once per contact per step, statically dispatched.
///
///     struct MyLaw {
///       ContactResponse<Dim> force(const ContactKinematics<Dim>&, ContactHistory<Dim>&) const;
///       SpringStiffness stiffness(Real area) const;   // for the stable time step
///       bool bonds_initial_contacts() const;          // contacts present at the start bond
///     };
///
/// See docs/concepts/contact_law.md for the contract (signs, energy terms).
#include "femdem/contact/kinematics.hpp"

#include <concepts>

namespace femdem::contact {

/// Normal and tangential springs of a contact of the given area, N/m (stable-step estimate).
struct SpringStiffness {
  Real normal = 0;
  Real shear = 0;
  Real damping_ratio = 0;  ///< of a normal dashpot (it lowers the stable step: (√(1 + ζ²) − ζ))
};

template <class L, int Dim>
concept ContactLaw = requires(const L& law, const ContactKinematics<Dim>& k, ContactHistory<Dim>& h, Real area) {
  { law.force(k, h) } -> std::same_as<ContactResponse<Dim>>;
  { law.stiffness(area) } -> std::same_as<SpringStiffness>;
  { law.bonds_initial_contacts() } -> std::convertible_to<bool>;
};

/// Checks a contact slot once, with a readable message (the Simulator's static_assert).
template <class L, int Dim>
constexpr bool check_contact_law() {
  static_assert(ContactLaw<L, Dim>,
                "femdem::contact::ContactLaw: the contact law must model femdem::contact::ContactLaw<Dim>: "
                "ContactResponse<Dim> force(const ContactKinematics<Dim>&, ContactHistory<Dim>&) const, "
                "SpringStiffness stiffness(Real area) const and bool bonds_initial_contacts() const "
                "(see contact/concepts.hpp and docs/concepts/contact_law.md)");
  return ContactLaw<L, Dim>;
}

/// The energy in a contact's shear spring of the given area (½ |f_t|² / k_s): what is booked as
/// slip work when a contact vanishes and its spring relaxes by sliding.
template <class Law, int Dim>
[[nodiscard]] Real shear_spring_energy(const Law& law, const ContactHistory<Dim>& h, Real area) {
  const Real ks = law.stiffness(area).shear;
  return ks > 0 ? 0.5 * h.shear_force.squaredNorm() / ks : 0;
}

}  // namespace femdem::contact
