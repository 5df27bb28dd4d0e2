#pragma once
/// \file contact/kinematics.hpp
/// What a contact law sees of one contact (ContactKinematics), what it keeps between steps
/// (ContactHistory) and what it returns (ContactResponse). The library computes the kinematics
/// and walks the lists; a law only turns one kinematic state into one force.
///
/// Conventions: the contact is between a particle `i` and an other side `j` (a particle or a
/// point of a block's boundary). `normal` is the unit vector from j to i; `overlap` is positive
/// when the bodies interpenetrate; `relative_velocity` is the velocity of i's surface point
/// minus j's at the contact point; the returned force acts on i (−force acts on j).
#include "femdem/core/types.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace femdem::contact {

/// What a contact is between: the law may treat them differently (a Hertzian law takes the
/// partner's curvature from it; a flat wall or facet has none).
enum class ContactKind : std::uint8_t {
  particle_pair,   ///< two particles
  particle_wall,   ///< a particle and a rigid plane wall (contact/plane_wall.hpp)
  particle_facet,  ///< a particle and a point of a block's boundary (facet, edge or vertex)
  face             ///< a boundary node of a block pressed into a facet of it (face contact)
};

/// The reduced radius R* = r_i r_j / (r_i + r_j) of two curved bodies; r_i against a flat one
/// (r_j = ∞).
[[nodiscard]] constexpr Real reduced_radius(Real ri, Real rj) {
  if (!(rj < infinity)) return ri;
  if (!(ri < infinity)) return rj;
  return ri * rj / (ri + rj);
}

/// What a contact is, without where it is: the data a law's stiffness() sees for the stable step
/// (estimated at each list build for every candidate, as if touching).
template <int Dim>
struct ContactGeometry {
  ContactKind kind = ContactKind::particle_pair;
  Real area = 0;               ///< contact_area(): the stiffness-per-area laws' multiplier
  Real radius = 0;             ///< particle i's (a face contact: the node's share length)
  Real partner_radius = infinity;  ///< the other body's (∞: flat — a wall, a facet, a face)
  Real effective_mass = 0;     ///< m_i m_j / (m_i + m_j)
  [[nodiscard]] Real reduced_radius() const { return contact::reduced_radius(radius, partner_radius); }
};

template <int Dim>
struct ContactKinematics {
  Vec<Dim> normal = Vec<Dim>::Zero();
  Real overlap = 0;
  Vec<Dim> relative_velocity = Vec<Dim>::Zero();
  Vec<Dim> point = Vec<Dim>::Zero();
  Real effective_mass = 0;    ///< m_i m_j / (m_i + m_j); m_i against a block's point
  Real effective_radius = 0;  ///< the smaller radius (the particle's against a block)
  Real radius = 0;            ///< particle i's radius (a face contact: the node's share length)
  Real partner_radius = infinity;  ///< the other particle's; ∞ against a wall, a facet or a face
  ContactKind kind = ContactKind::particle_pair;
  Real area = 0;              ///< the contact's area (contact_area), the stiffnesses' multiplier
  Real dt = 0;                ///< the step over which relative_velocity acts (the position step)
  Real dt_velocity = 0;       ///< the velocity step of the update that applied the last pass's
                              ///< forces, ½(Δt_prev + Δt): the work of those forces over it is
                              ///< Δt_velocity F · ½(v_rel then + v_rel now)
  bool with_stored_energy = true;  ///< whether the response's stored_energy is wanted this step
                                   ///< (the ledger samples it; a law may fill it always)
  [[nodiscard]] Real reduced_radius() const { return contact::reduced_radius(radius, partner_radius); }
  /// What the contact is, for a law's stiffness() (the same data the stable step gave it).
  [[nodiscard]] ContactGeometry<Dim> geometry() const { return {kind, area, radius, partner_radius, effective_mass}; }
};

/// What every contact of one pass shares: the position step just taken, the velocity step of the
/// update that applied the last pass's forces, and whether the stored energy is wanted.
struct PassClock {
  Real dt = 0;
  Real dt_velocity = 0;
  bool with_stored_energy = true;
};

/// One contact's kinematics from its parts — what each kind of contact supplies (the pass does
/// the rest); effective_radius is the smaller of the two radii.
template <int Dim>
[[nodiscard, gnu::always_inline]] inline ContactKinematics<Dim> make_kinematics(
    ContactKind kind, const Vec<Dim>& normal, Real overlap, const Vec<Dim>& point, const Vec<Dim>& relative_velocity,
    Real effective_mass, Real radius, Real partner_radius, Real area, const PassClock& clock) {
  ContactKinematics<Dim> k;
  k.normal = normal;
  k.overlap = overlap;
  k.relative_velocity = relative_velocity;
  k.point = point;
  k.effective_mass = effective_mass;
  k.effective_radius = std::min(radius, partner_radius);
  k.radius = radius;
  k.partner_radius = partner_radius;
  k.kind = kind;
  k.area = area;
  k.dt = clock.dt;
  k.dt_velocity = clock.dt_velocity;
  k.with_stored_energy = clock.with_stored_energy;
  return k;
}

/// The springs' state carried from step to step (in the global frame; the detector rotates the
/// tangential force onto each step's tangent plane before the law sees it). A law that needs more
/// declares `using History = ...` derived from it (contact/concepts.hpp): the library keeps that
/// type instead, copies it as bytes, and resets it to `{}` when the contact ends.
template <int Dim>
struct ContactHistory {
  Vec<Dim> shear_force = Vec<Dim>::Zero();
  Vec<Dim> dashpot_force = Vec<Dim>::Zero();  ///< the normal dashpot's force of the last pass, on i
  Real dashpot_power = 0;  ///< that force times the relative velocity of that pass: with the next
                           ///< pass's velocity it gives the force's exact work over the step between
  Real normal_velocity = 0;  ///< the relative normal velocity of the last pass
  Real normal_force = 0;     ///< the total normal force of the last pass (on i, along the normal)
  Real overlap = 0;        ///< of the last pass: the normal spring's energy at the half step
                           ///< between is ½ k δ_last δ (the measure that central differences keep)
  Real entry_energy = 0;   ///< that measure when the contact began (½ k δ δ_before, δ_before < 0:
                           ///< the gap a step earlier); the spring holds ½ k δ_last δ − this
  bool bonded = false;     ///< cohesion and tensile strength act until the bond breaks
  bool touching = false;   ///< the law has seen the contact touch (false: a contact that is new)
};

template <int Dim>
struct ContactResponse {
  Vec<Dim> force = Vec<Dim>::Zero();  ///< on particle i, at the contact point
  Real stored_energy = 0;             ///< in the springs after this step (if asked)
  Real slip_dissipation = 0;          ///< this step's frictional work
  Real damping_dissipation = 0;       ///< this step's dashpot work
  bool separated = false;             ///< no force: the contact may be forgotten
};

/// The area that turns stiffness per area (Pa/m) into a spring (N/m): the cross-section of the
/// smaller body at the contact — 2 r t in 2D (a disk of thickness t), π r² in 3D.
template <int Dim>
[[nodiscard]] constexpr Real contact_area(Real radius, Real thickness) {
  if constexpr (Dim == 2) return 2 * radius * thickness;
  else return std::numbers::pi * radius * radius;
}

/// The history carried onto this step's tangent plane, its magnitude kept.
template <int Dim>
[[gnu::always_inline]] inline void rotate_onto(ContactHistory<Dim>& h, const Vec<Dim>& n) {
  const Real along = h.shear_force.dot(n);
  if (along == 0) return;  // on the plane already (or no shear force)
  h.shear_force -= along * n;
  const Real after2 = h.shear_force.squaredNorm();
  if (!(after2 > 0)) {  // the force was along the normal: nothing of it is tangential
    h.shear_force.setZero();
    return;
  }
  // the magnitude is restored by sqrt(1 + e), e = along² / after2. In a packing at rest
  // 1 + e/2 rounds to 1: nothing to do (and no division). A step turns the normal little
  // (e ~ the angle², ≤ 1e-6), where the series' error e³/16 is below rounding.
  if (along * along < 0x1p-52 * after2) return;
  const Real e = along * along / after2;
  h.shear_force *= e < 1e-6 ? 1 + e * (0.5 - 0.125 * e) : std::sqrt(1 + e);
}


}  // namespace femdem::contact
