#pragma once
/// \file dem/particle_update.hpp
/// Central differences for the particles, the same scheme and step as the nodes
/// (time/central_difference.hpp): translation with gravity, rotation about the centre
/// (I ω̇ = M), the damping model applied per dof. Sums the energy terms of the step; zeroes the
/// forces and moments for the next contact pass. Chunks of particles run on `threads` threads,
/// the sums taken per chunk and added in chunk order (the same bits for any number).
#include "femdem/core/parallel.hpp"
#include "femdem/dem/particle_set.hpp"
#include "femdem/time/damping.hpp"

#include <array>

namespace femdem::dem {

struct ParticleStepSums {
  Real kinetic = 0;       ///< ½ Σ (m |v|² + I |ω|²) at the half step
  Real gravity_work = 0;  ///< Δt_n Σ m g · v^n
  Real damping_work = 0;  ///< −Δt_n Σ f_damp · v^n (≥ 0)
};

template <int Dim, Damping D>
ParticleStepSums update_particles(ParticleSet<Dim>& p, const Vec<Dim>& gravity, Real dt_velocity, Real dt_position,
                                  const D& damping, int threads = 1) {
  constexpr int rot = rotation_dim<Dim>;
  auto x = p.positions();
  auto v = p.velocities();
  auto w = p.angular_velocities();
  auto f = p.forces();
  auto moment = p.moments();
  const auto m = p.mass();
  const auto inertia = p.inertia();
  // per chunk: 2 × kinetic, gravity power, damping power; added in chunk order. Each particle's
  // dofs are summed first and the chunk's sums take one term per particle: a chain of one add
  // per particle instead of one per dof (the adds' latency bound the loop)
  const auto sums = parallel::sum_chunks<3>(p.size(), threads, [&](Index lo, Index hi) {
    std::array<Real, 3> s{};
    for (Index i = lo; i < hi; ++i) {
      const Real mi = m[std::size_t(i)], Ii = inertia[std::size_t(i)];
      const Real inv_m = 1 / mi;
      Real v2 = 0, gravity_power = 0, damping_power = 0;
      for (int k = 0; k < Dim; ++k) {
        const std::size_t d = std::size_t(i) * Dim + k;
        const Real F = f[d] + mi * gravity[k];
        const Real v0 = v[d];
        const DampedUpdate u = damping.update(v0, F, inv_m, mi, dt_velocity);
        const Real vn = 0.5 * (v0 + u.velocity);
        v[d] = u.velocity;
        x[d] += dt_position * u.velocity;
        f[d] = 0;
        v2 += u.velocity * u.velocity;
        gravity_power += gravity[k] * vn;
        if constexpr (dissipates<D>) damping_power -= u.force * vn;
      }
      Real w2 = 0;
      if (p.rotation_locked(ParticleId(i))) {
        for (int k = 0; k < rot; ++k) moment[std::size_t(i) * rot + k] = 0;
      } else {
        const Real inv_I = 1 / Ii;
        for (int k = 0; k < rot; ++k) {
          const std::size_t d = std::size_t(i) * rot + k;
          const Real w0 = w[d];
          const DampedUpdate u = damping.update(w0, moment[d], inv_I, Ii, dt_velocity);
          w[d] = u.velocity;
          moment[d] = 0;
          w2 += u.velocity * u.velocity;
          if constexpr (dissipates<D>) damping_power -= u.force * 0.5 * (w0 + u.velocity);
        }
      }
      s[0] += mi * v2 + Ii * w2;
      s[1] += mi * gravity_power;
      s[2] += damping_power;
    }
    return s;
  });
  ParticleStepSums s;
  s.kinetic = 0.5 * sums[0];
  s.gravity_work = sums[1] * dt_velocity;
  s.damping_work = sums[2] * dt_velocity;
  return s;
}

}  // namespace femdem::dem
