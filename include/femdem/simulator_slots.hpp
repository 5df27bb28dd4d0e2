#pragma once
/// \file simulator_slots.hpp
/// The Simulator's contact slot: NoContact (no particles, no contact detection), the stand-in
/// that takes the place of a law failing its concept check, and the DEM half that a Simulator
/// with a contact law holds (an empty type without one).
#include "femdem/contact/contact_detector.hpp"
#include "femdem/contact/face_contact.hpp"
#include "femdem/contact/plane_wall.hpp"
#include "femdem/dem/particle_set.hpp"

#include <optional>
#include <type_traits>
#include <vector>

namespace femdem {

/// The empty contact slot: no particles, no contact detection.
struct NoContact {};
/// Whether a contact slot holds a law (the constraint of the Simulator's DEM members).
template <class L>
inline constexpr bool has_contact_law = !std::is_same_v<L, NoContact>;

namespace detail {
template <class L, int Dim>
constexpr bool check_contact_slot() {
  if constexpr (std::is_same_v<L, NoContact>) return true;
  else return contact::check_contact_law<L, Dim>();
}
/// Takes the place of a contact law that failed its check (no cascade of errors).
template <int Dim>
struct StandInContactLaw {
  contact::ContactResponse<Dim> force(const contact::ContactKinematics<Dim>&, contact::ContactHistory<Dim>&) const { return {}; }
  contact::SpringStiffness stiffness(Real) const { return {}; }
  bool bonds_initial_contacts() const { return false; }
};
/// The DEM half of a Simulator with a contact slot (an empty type without one).
template <int Dim, class Law, bool present>
struct DemSlot {};
template <int Dim, class Law>
struct DemSlot<Dim, Law, true> {
  ParticleSet<Dim> particles;
  std::optional<contact::ContactDetector<Dim, Law>> detector;
  std::optional<contact::FaceContact<Dim, contact::history_t<Law, Dim>>> faces;  ///< the detector's peer, when on
  std::vector<Real> node_lambda;  ///< with faces: the stable-step node shares of both, summed
  contact::BlockBoundary<Dim> boundary;
  std::vector<contact::PlaneWall<Dim>> walls;  ///< handed to the detector when it is made
  bool face_contact = false;                   ///< made with the detector
  Real steps_per_collision = -1;               ///< handed to the detector (negative: its default)
  std::vector<Real> node_force;
};
}  // namespace detail

}  // namespace femdem
