#pragma once
/// \file conversion/rules.hpp
/// The conversion slot of the Simulator: what happens to an element whose material reached its
/// limit (Material::reached_limit, the seed's Eq. 3 trigger: e^ps ≥ ē^ps or e^pt ≥ ē^pt).
///
///   NoConversion       the element stays, with its residual (softened) strength
///   DeleteElement      the element is removed and nothing replaces it — the death-element method
///                      the seed argues against, kept for comparison
///   InscribedParticle  the seed's rule: one particle at the element's centroid, its radius the
///                      shortest distance from the centroid to the element's sides/faces (less
///                      conversion::radius_clearance of it)
///   ParticleCluster    beyond the seed: one particle in each simplex that joins the centroid to a
///                      side/face (3 in a triangle, 4 in a quad or a tet, 12 in a hex), each the
///                      simplex's inscribed circle/sphere with the simplex's share of the mass
///
/// A rule states what it does at compile time, so that the Simulator compiles only the work the
/// rule needs. A rule that creates particles says so (`creates_particles`) and lays them out in
/// `seeds()`: centres, radii, masses and rotational inertias. The Simulator then gives them the
/// element's momentum and angular momentum, its stress and material (see docs/concepts/conversion_rule.md).
#include "femdem/conversion/element_geometry.hpp"

#include <Eigen/Eigenvalues>

#include <concepts>
#include <vector>

namespace femdem {

template <class R>
concept ConversionRule = requires {
  { R::removes_elements } -> std::convertible_to<bool>;
};

/// One particle a rule makes of an element.
template <int Dim>
struct ParticleSeed {
  Vec<Dim> centre = Vec<Dim>::Zero();
  Real radius = 0, mass = 0, inertia = 0;
};

/// Whether a rule creates particles (an optional flag: rules without it create none).
template <class R>
inline constexpr bool creates_particles_v = [] {
  if constexpr (requires { { R::creates_particles } -> std::convertible_to<bool>; }) return bool(R::creates_particles);
  else return false;
}();

/// What a particle-creating rule must also provide, for every shape of the dimension.
template <class R, class S, int Dim>
concept ParticleSeeding = requires(const conversion::Corners<S, Dim>& xe, const Eigen::Matrix<Real, S::n_nodes, 1>& m,
                                   std::vector<ParticleSeed<Dim>>& out) {
  R::template seeds<S, Dim>(xe, m, out);
};

struct NoConversion {
  static constexpr bool removes_elements = false;
};

struct DeleteElement {
  static constexpr bool removes_elements = true;
};

/// The flags of the rules that replace an element by particles.
struct ParticleRule {
  static constexpr bool removes_elements = true;
  static constexpr bool creates_particles = true;
};

/// The seed's rule. The particle's mass is the element's (Σ m_a) and its inertia the element's
/// about the centroid: Σ m_a |x_a − c|² in 2D, the largest principal value of
/// Σ m_a (|d_a|² 1 − d_a d_aᵀ) in 3D. With it the particle keeps the element's angular momentum
/// exactly and never more than the element's rotational kinetic energy.
struct InscribedParticle : ParticleRule {

  template <ElementShape S, int Dim>
  static void seeds(const conversion::Corners<S, Dim>& xe, const Eigen::Matrix<Real, S::n_nodes, 1>& m,
                    std::vector<ParticleSeed<Dim>>& out) {
    const Vec<Dim> c = conversion::mass_centre<S, Dim>(xe, m);
    Real inertia = 0;
    if constexpr (Dim == 2) {
      for (int a = 0; a < S::n_nodes; ++a) inertia += m[a] * (xe.col(a) - c).squaredNorm();
    } else {
      Mat<3> J = Mat<3>::Zero();
      for (int a = 0; a < S::n_nodes; ++a) {
        const Vec<3> d = xe.col(a) - c;
        J += m[a] * (d.squaredNorm() * Mat<3>::Identity() - d * d.transpose());
      }
      inertia = Eigen::SelfAdjointEigenSolver<Mat<3>>(J, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
    }
    out.push_back({c, (1 - conversion::radius_clearance) * conversion::distance_to_faces<S, Dim>(xe, c), m.sum(), inertia});
  }
};

/// A cluster: the element is cut into the simplices that join its centroid to its sides/faces;
/// each gets the particle inscribed in it, with the simplex's share of the element's mass and the
/// inertia of a disk (½ m r²) or a sphere (⅖ m r²). The particles touch neither each other nor the
/// element's neighbours (each lies inside its own simplex).
struct ParticleCluster : ParticleRule {

  template <ElementShape S, int Dim>
  static void seeds(const conversion::Corners<S, Dim>& xe, const Eigen::Matrix<Real, S::n_nodes, 1>& m,
                    std::vector<ParticleSeed<Dim>>& out) {
    const Vec<Dim> c = conversion::mass_centre<S, Dim>(xe, m);
    const std::size_t first = out.size();
    Real measure = 0;
    conversion::for_each_face_simplex<S, Dim>(xe, c, [&](const std::array<Vec<Dim>, Dim + 1>& simplex) {
      const auto s = conversion::insphere<Dim>(simplex);
      out.push_back({s.centre, (1 - conversion::radius_clearance) * s.radius, s.measure, 0});
      measure += s.measure;
    });
    const Real total = m.sum();
    for (std::size_t i = first; i < out.size(); ++i) {
      out[i].mass = total * out[i].mass / measure;
      out[i].inertia = (Dim == 2 ? 0.5 : 0.4) * out[i].mass * out[i].radius * out[i].radius;
    }
  }
};

static_assert(ConversionRule<NoConversion> && ConversionRule<DeleteElement> && ConversionRule<InscribedParticle> &&
              ConversionRule<ParticleCluster>);

}  // namespace femdem
