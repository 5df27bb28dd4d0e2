#pragma once
/// \file dem/particle_set.hpp
/// Discrete particles (disks in 2D, spheres in 3D), struct-of-arrays, and Particle<Dim>, the view
/// of one of them. Rotation has one component in 2D (about z) and three in 3D.
#include "femdem/core/error.hpp"
#include "femdem/core/sym_tensor.hpp"
#include "femdem/core/types.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <span>
#include <vector>

namespace femdem {

template <int Dim>
inline constexpr int rotation_dim = Dim == 2 ? 1 : 3;

template <int Dim>
class ParticleSet;

/// A light view of one particle (valid while its ParticleSet lives and does not reallocate).
template <int Dim>
class Particle {
 public:
  Particle(const ParticleSet<Dim>& set, ParticleId id) : set_(&set), id_(id) {}
  [[nodiscard]] ParticleId id() const { return id_; }
  [[nodiscard]] Vec<Dim> position() const { return set_->position(id_); }
  [[nodiscard]] Vec<Dim> velocity() const { return set_->velocity(id_); }
  [[nodiscard]] Real radius() const { return set_->radius()[std::size_t(id_.value)]; }
  [[nodiscard]] Real mass() const { return set_->mass()[std::size_t(id_.value)]; }
  [[nodiscard]] Real inertia() const { return set_->inertia()[std::size_t(id_.value)]; }

 private:
  const ParticleSet<Dim>* set_;
  ParticleId id_;
};

/// What a particle made from a converted element carries over from it (see conversion/rules.hpp):
/// its mass and rotational inertia are the element's, not those of a disk or sphere of its radius.
template <int Dim>
struct InheritedParticle {
  Vec<Dim> position = Vec<Dim>::Zero();
  Real radius = 0, mass = 0, inertia = 0;
  Vec<Dim> velocity = Vec<Dim>::Zero();
  Eigen::Matrix<Real, rotation_dim<Dim>, 1> angular_velocity = Eigen::Matrix<Real, rotation_dim<Dim>, 1>::Zero();
  std::uint16_t material = 0;
  Index element = -1;                   ///< the element it replaces
  Voigt<Dim> stress = Voigt<Dim>::Zero();  ///< the element's stress (Gauss-point mean) at conversion
};

/// Particle storage: one array per field, indexed by ParticleId. In 2D the particles are disks of
/// the model's thickness (mass ρ π r² t, inertia ½ m r²); in 3D spheres (ρ 4/3 π r³, 2/5 m r²).
/// A particle made by conversion has the mass and inertia of its element instead, and keeps the
/// element's id and stress (origin_element(), inherited_stress(); -1 and zero for the others).
template <int Dim>
class ParticleSet {
  static_assert(Dim == 2 || Dim == 3, "femdem::ParticleSet<Dim>: Dim must be 2 or 3");

 public:
  static constexpr int rot = rotation_dim<Dim>;

  explicit ParticleSet(Real thickness = 1) : thickness_(Dim == 2 ? thickness : 1) {
    if (!(thickness_ > 0))
      throw InputError("ParticleSet", fmt::format("thickness must be positive (got {})", thickness), "give it in m");
  }

  /// Adds a particle; returns its id. Throws InputError for a non-positive radius or density.
  ParticleId add(const Vec<Dim>& x, Real radius, Real density, const Vec<Dim>& v = Vec<Dim>::Zero(),
                 std::uint16_t material = 0) {
    if (!(radius > 0) || !std::isfinite(radius))
      throw InputError("ParticleSet", fmt::format("particle {}: radius must be positive (got {})", size(), radius),
                       "give the radius in m");
    if (!(density > 0) || !std::isfinite(density))
      throw InputError("ParticleSet", fmt::format("particle {}: density must be positive (got {})", size(), density),
                       "give kg/m^3, e.g. 2000");
    if (!x.allFinite() || !v.allFinite())
      throw InputError("ParticleSet", fmt::format("particle {}: position or velocity is not finite", size()),
                       "check the particle file or generator");
    const Real m = Dim == 2 ? density * std::numbers::pi * radius * radius * thickness_
                            : density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
    InheritedParticle<Dim> b;
    b.position = x;
    b.radius = radius;
    b.mass = m;
    b.inertia = (Dim == 2 ? 0.5 : 0.4) * m * radius * radius;
    b.velocity = v;
    b.material = material;
    return append(b);
  }

  /// Adds the particle of a converted element (its mass, inertia, motion and stress as given).
  ParticleId add(const InheritedParticle<Dim>& b) {
    if (!(b.radius > 0) || !(b.mass > 0) || !(b.inertia > 0) || !b.position.allFinite() || !b.velocity.allFinite() ||
        !b.angular_velocity.allFinite())
      throw InputError("ParticleSet", fmt::format("particle {} of element {}: radius {}, mass {}, inertia {}", size(),
                                                  b.element, b.radius, b.mass, b.inertia),
                       "a converted element must be non-degenerate: check the mesh and the conversion rule");
    return append(b);
  }

  /// Keeps a particle from rotating (ω stays 0; its moments do nothing), as a block sliding
  /// rather than a disk rolling.
  void lock_rotation(ParticleId p, bool locked = true) { rotation_locked_[std::size_t(p.value)] = locked; }
  [[nodiscard]] bool rotation_locked(ParticleId p) const { return rotation_locked_[std::size_t(p.value)] != 0; }

  [[nodiscard]] Index size() const { return Index(r_.size()); }
  [[nodiscard]] bool empty() const { return r_.empty(); }
  [[nodiscard]] Real thickness() const { return thickness_; }
  [[nodiscard]] Particle<Dim> operator[](ParticleId p) const { return {*this, p}; }

  [[nodiscard]] Vec<Dim> position(ParticleId p) const { return Eigen::Map<const Vec<Dim>>(x_.data() + std::size_t(p.value) * Dim); }
  [[nodiscard]] Vec<Dim> velocity(ParticleId p) const { return Eigen::Map<const Vec<Dim>>(v_.data() + std::size_t(p.value) * Dim); }

  // The arrays (n × Dim, n × rotation_dim or n), for kernels.
  [[nodiscard]] std::span<const Real> positions() const { return x_; }
  [[nodiscard]] std::span<Real> positions() { return x_; }
  [[nodiscard]] std::span<const Real> velocities() const { return v_; }
  [[nodiscard]] std::span<Real> velocities() { return v_; }
  [[nodiscard]] std::span<const Real> angular_velocities() const { return w_; }
  [[nodiscard]] std::span<Real> angular_velocities() { return w_; }
  [[nodiscard]] std::span<const Real> forces() const { return f_; }
  [[nodiscard]] std::span<Real> forces() { return f_; }
  [[nodiscard]] std::span<const Real> moments() const { return moment_; }
  [[nodiscard]] std::span<Real> moments() { return moment_; }
  [[nodiscard]] std::span<const Real> radius() const { return r_; }
  [[nodiscard]] std::span<const Real> mass() const { return m_; }
  [[nodiscard]] std::span<const Real> inertia() const { return inertia_; }
  [[nodiscard]] std::span<const std::uint16_t> material() const { return material_; }
  /// The element a particle was made from (-1: added as a particle).
  [[nodiscard]] std::span<const Index> origin_element() const { return origin_; }
  /// The stress of that element at conversion, n × voigt_size (zero for the others).
  [[nodiscard]] std::span<const Real> inherited_stress() const { return stress_; }

  /// ½ Σ (m v² + I ω²) over the particles.
  [[nodiscard]] Real kinetic_energy() const {
    Real k = 0;
    for (Index i = 0; i < size(); ++i) {
      k += m_[std::size_t(i)] * velocity(ParticleId(i)).squaredNorm();
      for (int a = 0; a < rotation_dim<Dim>; ++a) {
        const Real w = w_[std::size_t(i) * rotation_dim<Dim> + a];
        k += inertia_[std::size_t(i)] * w * w;
      }
    }
    return 0.5 * k;
  }

  /// Largest radius (0 when empty).
  [[nodiscard]] Real max_radius() const {
    Real r = 0;
    for (Real x : r_) r = std::max(r, x);
    return r;
  }

 private:
  ParticleId append(const InheritedParticle<Dim>& b) {
    for (int k = 0; k < Dim; ++k) {
      x_.push_back(b.position[k]);
      v_.push_back(b.velocity[k]);
      f_.push_back(0);
    }
    for (int k = 0; k < rot; ++k) {
      w_.push_back(b.angular_velocity[k]);
      moment_.push_back(0);
    }
    r_.push_back(b.radius);
    m_.push_back(b.mass);
    inertia_.push_back(b.inertia);
    material_.push_back(b.material);
    rotation_locked_.push_back(0);
    origin_.push_back(b.element);
    for (int k = 0; k < voigt_size<Dim>; ++k) stress_.push_back(b.stress[k]);
    return ParticleId(size() - 1);
  }

  Real thickness_;

 public:
  /// Every particle's state (core/checkpoint.hpp); the thickness is the set-up's.
  template <class Archive>
  void serialize(Archive& ar) {
    ar(x_, v_, w_, f_, moment_, r_, m_, inertia_, stress_, origin_, material_, rotation_locked_);
    if constexpr (Archive::loading) {
      const std::size_t n = r_.size();
      const bool consistent = x_.size() == n * Dim && v_.size() == n * Dim && f_.size() == n * Dim &&
                              w_.size() == n * rotation_dim<Dim> && moment_.size() == n * rotation_dim<Dim> &&
                              m_.size() == n && inertia_.size() == n && stress_.size() == n * voigt_size<Dim> &&
                              origin_.size() == n && material_.size() == n && rotation_locked_.size() == n;
      if (!consistent) ar.fail("the particles' arrays have different lengths");
    }
  }

 private:
  std::vector<Real> x_, v_, w_, f_, moment_, r_, m_, inertia_, stress_;
  std::vector<Index> origin_;
  std::vector<std::uint16_t> material_;
  std::vector<std::uint8_t> rotation_locked_;
};

}  // namespace femdem
