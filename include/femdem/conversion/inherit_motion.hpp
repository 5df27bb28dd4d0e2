#pragma once
/// \file conversion/inherit_motion.hpp
/// The particles of one converted element with the element's motion. What is conserved:
///  - mass: Σ m_i = Σ m_a (the lumped shares that leave the nodes), exactly;
///  - linear momentum: each particle moves with v̄ + ω × d_i, v̄ = Σ m_a v_a / m, and
///    Σ m_i d_i = 0 (d_i from the particles' mass centre x̄), so Σ m_i v_i = Σ m_a v_a exactly;
///  - angular momentum about x̄ (hence about any point): ω solves J ω = L with
///    L = Σ m_a (x_a − x̄) × v_a and J = Σ m_i (|d_i|² 1 − d_i d_iᵀ) + Σ I_i 1 the particles'
///    inertia about x̄, exactly;
///  - kinetic energy is not conserved: the particles carry ½ m |v̄|² + ½ ω·J ω; the rest of the
///    element's nodal kinetic energy (its deformation rate) and its strain energy go to the
///    ledger's conversion term. With the seed's one particle (InscribedParticle, whose inertia is
///    the element's in 2D and its largest principal inertia in 3D) the particles never carry more
///    than the element had.
#include "femdem/conversion/rules.hpp"
#include "femdem/dem/particle_set.hpp"

#include <vector>

namespace femdem::conversion {

/// Appends the particles that `Rule` makes of an element with current corners xe, nodal
/// velocities ve and lumped nodal masses m (their material, element and stress left for the
/// caller). Returns their kinetic energy.
template <class Rule, ElementShape S, int Dim>
Real make_particles(const Corners<S, Dim>& xe, const Corners<S, Dim>& ve, const Eigen::Matrix<Real, S::n_nodes, 1>& m,
                    std::vector<ParticleSeed<Dim>>& seeds, std::vector<InheritedParticle<Dim>>& out) {
  using Rot = Eigen::Matrix<Real, rotation_dim<Dim>, 1>;
  auto cross = [](const Vec<Dim>& a, const Vec<Dim>& b) -> Rot {
    if constexpr (Dim == 2) return Rot(a.x() * b.y() - a.y() * b.x());
    else return a.cross(b);
  };
  seeds.clear();
  Rule::template seeds<S, Dim>(xe, m, seeds);
  const Real mass = m.sum();
  const Vec<Dim> v_mean = ve * m / mass;
  Vec<Dim> centre = Vec<Dim>::Zero();
  Real seeded = 0;
  for (const auto& s : seeds) {
    centre += s.mass * s.centre;
    seeded += s.mass;
  }
  centre /= seeded;
  Rot L = Rot::Zero();
  for (int a = 0; a < S::n_nodes; ++a) L += m[a] * cross(Vec<Dim>(xe.col(a) - centre), Vec<Dim>(ve.col(a)));
  Eigen::Matrix<Real, rotation_dim<Dim>, rotation_dim<Dim>> J;
  J.setZero();
  for (const auto& s : seeds) {
    const Vec<Dim> d = s.centre - centre;
    if constexpr (Dim == 2) J(0, 0) += s.mass * d.squaredNorm() + s.inertia;
    else J += s.mass * (d.squaredNorm() * Mat<3>::Identity() - d * d.transpose()) + s.inertia * Mat<3>::Identity();
  }
  const Rot w = J.inverse() * L;
  Real kinetic = 0;
  for (const auto& s : seeds) {
    InheritedParticle<Dim> p;
    const Vec<Dim> d = s.centre - centre;
    p.position = s.centre;
    p.radius = s.radius;
    p.mass = s.mass;
    p.inertia = s.inertia;
    p.angular_velocity = w;
    if constexpr (Dim == 2) p.velocity = v_mean + w[0] * Vec<2>(-d.y(), d.x());
    else p.velocity = v_mean + w.cross(d);
    kinetic += 0.5 * s.mass * p.velocity.squaredNorm() + 0.5 * s.inertia * w.squaredNorm();
    out.push_back(p);
  }
  return kinetic;
}

}  // namespace femdem::conversion
