#pragma once
/// \file material/mohr_coulomb_softening.hpp
/// Strain-softening Mohr–Coulomb with a tension cutoff: the FLAC formulation the seed uses
/// (Eq. 2-3; ../shared/reference/constitutive-and-time-step.md).
///
/// Convention: compression negative, σ1 ≤ σ2 ≤ σ3 (σ1 the most compressive); in plane strain
/// σ_zz takes part in the ordering. Per step: elastic trial → principal stresses → shear and/or
/// tension correction chosen by the domain function h (one pass, trial principal directions
/// kept) → the plastic strain increments update e^ps and e^pt → C, T (and φ, ψ from tables)
/// soften for the next step (Eq. 3, or piecewise-linear tables).
///
///   f^s = σ1 − σ3 N_φ + 2C √N_φ  (< 0: violated),   g^s = σ1 − σ3 N_ψ
///   f^t: σ3 > σ^t,  σ^t = min(T, C / tan φ),         g^t = −σ3
///   h = σ3 − σ^t + α^P (σ1 − σ^P),  α^P = √(1 + N_φ²) + N_φ,  σ^P = σ^t N_φ − 2C √N_φ
///
/// Softening measures: Δe^ps = √(½[(Δε1^p − Δε_m)² + Δε_m² + (Δε3^p − Δε_m)²]),
/// Δε_m = (Δε1^p + Δε3^p)/3 (FLAC's; ≈ 1.216 |λ^s| at ψ = 10°), and Δe^pt = Σ tensile plastic
/// strain increments. A point reaches its limit — the conversion trigger — when e^ps ≥ ē^ps or
/// e^pt ≥ ē^pt. With a fracture energy G_f the limits follow the element size h (crack band):
/// ē^pt = 2 G_f^t / (T0 h) and ē^ps = 2 G_f^s / (C0 h), so that the energy dissipated per unit area
/// of a band one element wide does not depend on the mesh.
///
/// Heterogeneity (optional, RFPA's statistical strength): each element's C0 and T0 are scaled by
/// one factor w drawn from a Weibull distribution of modulus m normalised to mean 1,
///   P(w ≤ x) = 1 − exp(−(x Γ(1 + 1/m))^m),
/// from the material's seed and the element's index (core/random.hpp); the elastic constants
/// stay uniform, so the stable step is the uniform material's.
#include "femdem/core/error.hpp"
#include "femdem/core/random.hpp"
#include "femdem/material/concepts.hpp"
#include "femdem/material/elastic_parameters.hpp"
#include "femdem/core/piecewise_linear.hpp"
#include "femdem/material/principal_stress.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace femdem {

class MohrCoulombSoftening {
 public:
  struct Parameters {
    Real density = 0, young_modulus = 0, poisson_ratio = 0;
    Real cohesion = 0, tensile_strength = 0;        ///< C0, T0 (Pa)
    Real friction_angle = 0, dilation_angle = 0;    ///< φ, ψ (degrees)
    Real shear_strain_limit = 0;                    ///< ē^ps (C reaches 0)
    Real tensile_strain_limit = 0;                  ///< ē^pt (T reaches 0)
    /// Optional tables replacing Eq. 3: C, φ, ψ against e^ps and T against e^pt (degrees for
    /// angles). When a table is given, the limit is still ē^ps / ē^pt (the conversion trigger).
    PiecewiseLinear cohesion_table, friction_table, dilation_table, tension_table;
    /// Optional crack band: fracture energies (J/m²) that set ē^ps and ē^pt from the element size.
    Real shear_fracture_energy = 0, tensile_fracture_energy = 0;
    /// Optional heterogeneity: the Weibull modulus m of the elements' strength factor (0: a
    /// uniform material; at least 1 otherwise: lower m, wider scatter) and the seed of the draw.
    Real strength_weibull_modulus = 0;
    std::uint64_t strength_seed = 1;
  };

  /// Bits of State::mode.
  enum : std::uint8_t {
    shear_now = 1,        ///< yielded in shear in the last step
    tension_now = 2,      ///< yielded in tension in the last step
    yielded_shear = 4,    ///< has yielded in shear
    yielded_tension = 8,  ///< has yielded in tension
    limit_reached = 16,   ///< e^ps or e^pt reached its limit
  };

  struct State {
    Real e_ps = 0;               ///< equivalent shear plastic strain
    Real e_pt = 0;               ///< tensile plastic strain
    float shear_limit = 0;       ///< ē^ps of this point
    float tensile_limit = 0;     ///< ē^pt of this point
    float strength = 1;          ///< the point's factor on C and T (heterogeneity; 1 when uniform)
    std::uint8_t mode = 0;
  };

  static constexpr bool is_elastic = false;
  static constexpr std::array<std::string_view, 5> state_field_names{
      "plastic_shear_strain", "plastic_tensile_strain", "cohesion", "tensile_strength", "failure_mode"};

  /// The keys of a scene's `model = "mohr-coulomb-softening"` table (core/parameters.hpp).
  static constexpr std::string_view scene_model = "mohr-coulomb-softening";
  static constexpr auto parameter_keys() {
    using K = ParameterKey<Parameters>;
    using P = Parameters;
    return concat(elastic_parameter_keys<P>(), std::array{
        K::number("cohesion", &P::cohesion, optional_key, at_least(0), "give the cohesion in Pa"),
        K::number("tensile_strength", &P::tensile_strength, optional_key, at_least(0), "give the tensile strength in Pa"),
        K::number("friction_angle", &P::friction_angle, required, from_below(0, 90), "give the friction angle in degrees"),
        K::number("dilation_angle", &P::dilation_angle, optional_key, from_below(0, 90),
                  "give the angle in degrees, at most friction_angle (ψ > φ creates energy)"),
        K::number("shear_strain_limit", &P::shear_strain_limit, optional_key, at_least(0), "give the limit of e^ps (e.g. 0.01)"),
        K::number("tensile_strain_limit", &P::tensile_strain_limit, optional_key, at_least(0), "give the limit of e^pt (e.g. 0.001)"),
        K::number("shear_fracture_energy", &P::shear_fracture_energy, optional_key, at_least(0),
                  "give the shear fracture energy in J/m^2"),
        K::number("tensile_fracture_energy", &P::tensile_fracture_energy, optional_key, at_least(0),
                  "give the tensile fracture energy in J/m^2"),
        K::table("cohesion_table", &P::cohesion_table, "(plastic shear strain, cohesion in Pa) pairs"),
        K::table("friction_table", &P::friction_table, "(plastic shear strain, friction angle in degrees) pairs"),
        K::table("dilation_table", &P::dilation_table, "(plastic shear strain, dilation angle in degrees) pairs"),
        K::table("tension_table", &P::tension_table, "(plastic tensile strain, tensile strength in Pa) pairs"),
        K::number("strength_weibull_modulus", &P::strength_weibull_modulus, optional_key, finite_at_least(0),
                  "give the Weibull modulus m, e.g. 4"),
        K::count("strength_seed", &P::strength_seed, "give e.g. 1")});
  }
  /// The keys' ranges, and the rules between them: ψ ≤ φ; a strain limit where no fracture
  /// energy sets it; a Weibull modulus of 0 (uniform) or at least 1. Throws ParameterError.
  static void validate(const Parameters& p) {
    constexpr std::string_view name = "MohrCoulombSoftening";
    check_parameter_ranges(p, parameter_keys(), name);
    check_wave_speed(p, name);
    if (!(p.dilation_angle <= p.friction_angle))
      throw ParameterError(name, "dilation_angle", fmt::format("must lie in [0, friction_angle] (got {})", p.dilation_angle),
                           "give degrees: ψ > φ creates energy, usually ψ is well below φ");
    if (p.shear_fracture_energy == 0 && !(p.shear_strain_limit > 0))
      throw ParameterError(name, "shear_strain_limit",
                           fmt::format("must be positive where no shear_fracture_energy sets it (got {})", p.shear_strain_limit),
                           "give the limit of e^ps (e.g. 0.01)");
    if (p.tensile_fracture_energy == 0 && !(p.tensile_strain_limit > 0))
      throw ParameterError(name, "tensile_strain_limit",
                           fmt::format("must be positive where no tensile_fracture_energy sets it (got {})", p.tensile_strain_limit),
                           "give the limit of e^pt (e.g. 0.001)");
    if (!(p.strength_weibull_modulus == 0 || p.strength_weibull_modulus >= 1))
      throw ParameterError(name, "strength_weibull_modulus",
                           fmt::format("must be 0 (a uniform material) or at least 1 (got {})", p.strength_weibull_modulus),
                           "below 1 the most likely strength is zero; rock is usually modelled with m between 2 and 10");
  }

  explicit MohrCoulombSoftening(Parameters p) : p_(std::move(p)) {
    validate(p_);
    moduli_ = ElasticModuli::from_young_poisson(p_.young_modulus, p_.poisson_ratio);
    a1_ = moduli_.p_wave();
    a2_ = moduli_.lame();
    const Real phi = radians(p_.friction_angle), psi = radians(p_.dilation_angle);
    n_phi_ = (1 + std::sin(phi)) / (1 - std::sin(phi));
    n_psi_ = (1 + std::sin(psi)) / (1 - std::sin(psi));
    tan_phi_ = std::tan(phi);
    root_n_phi_ = std::sqrt(n_phi_);
    has_angle_tables_ = !p_.friction_table.empty() || !p_.dilation_table.empty();
    has_strength_tables_ = !p_.cohesion_table.empty() || !p_.tension_table.empty();
  }

  /// A linear-elastic material in a model of this type (never yields): how a scene mixes
  /// elastic and softening regions in one Simulator.
  [[nodiscard]] static MohrCoulombSoftening elastic(Real density, Real young_modulus, Real poisson_ratio) {
    Parameters p;
    p.density = density;
    p.young_modulus = young_modulus;
    p.poisson_ratio = poisson_ratio;
    p.cohesion = p.tensile_strength = infinity;
    p.shear_strain_limit = p.tensile_strain_limit = infinity;
    return MohrCoulombSoftening(p);
  }

  [[nodiscard]] const Parameters& parameters() const { return p_; }
  [[nodiscard]] Real density() const { return p_.density; }
  [[nodiscard]] ElasticModuli elastic_moduli() const { return moduli_; }

  /// Uniaxial compressive strength 2 C0 cos φ / (1 − sin φ) (the tension cutoff leaves it); of
  /// an element of factor 1 in a heterogeneous material.
  [[nodiscard]] Real unconfined_strength() const { return 2 * p_.cohesion * std::sqrt(n_phi_); }

  /// The Weibull quantile of modulus m at u, divided by the distribution's mean Γ(1 + 1/m).
  [[nodiscard]] static Real weibull_factor(Real m, Real u) {
    return std::pow(-std::log1p(-u), 1 / m) / std::tgamma(1 + 1 / m);
  }

  /// The strength factor of an element (1 for a uniform material).
  [[nodiscard]] Real strength_factor(Index element) const {
    if (p_.strength_weibull_modulus == 0) return 1;
    return weibull_factor(p_.strength_weibull_modulus, uniform_variate(p_.strength_seed, std::uint64_t(element)));
  }

  /// The strength factor and limits of a point in an element of size h (crack band when a
  /// fracture energy is given: with the element's own C0 and T0).
  [[nodiscard]] State initial_state(const PointInfo& info) const {
    State s;
    s.strength = float(strength_factor(info.element));
    const Real C0 = p_.cohesion * s.strength, T0 = p_.tensile_strength * s.strength;
    s.shear_limit = float(p_.shear_fracture_energy > 0 ? 2 * p_.shear_fracture_energy / (C0 * info.size)
                                                       : p_.shear_strain_limit);
    s.tensile_limit = float(p_.tensile_fracture_energy > 0 ? 2 * p_.tensile_fracture_energy / (T0 * info.size)
                                                           : p_.tensile_strain_limit);
    if (p_.tensile_fracture_energy > 0) {
      // the softening branch must be less steep than the elastic one, or the band snaps back
      const Real h_max = 2 * p_.tensile_fracture_energy * p_.young_modulus / (T0 * T0);
      if (info.size > h_max)
        throw InputError("MohrCoulombSoftening (crack band)",
                         fmt::format("an element of size {:.4g} m exceeds 2 G_f E / T0^2 = {:.4g} m, where softening "
                                     "snaps back",
                                     info.size, h_max),
                         "refine the mesh there or raise tensile_fracture_energy");
    }
    return s;
  }

  /// Current strengths of a state (Eq. 3 or the tables, times the point's strength factor).
  [[nodiscard]] Real cohesion(const State& s) const {
    const Real c0 = p_.cohesion * s.strength;
    if (has_strength_tables_ && !p_.cohesion_table.empty()) [[unlikely]] return p_.cohesion_table(s.e_ps) * s.strength;
    return s.e_ps == 0 ? c0 : c0 * std::max(Real(0), 1 - s.e_ps / s.shear_limit);
  }
  [[nodiscard]] Real tensile_strength(const State& s) const {
    const Real t0 = p_.tensile_strength * s.strength;
    if (has_strength_tables_ && !p_.tension_table.empty()) [[unlikely]] return p_.tension_table(s.e_pt) * s.strength;
    return s.e_pt == 0 ? t0 : t0 * std::max(Real(0), 1 - s.e_pt / s.tensile_limit);
  }

  template <int N>
  Real update(VoigtN<N>& stress, const VoigtN<N>& dstrain, State& st) const {
    // elastic trial
    const Real lt = a2_ * (dstrain[0] + dstrain[1] + dstrain[2]), two_mu = a1_ - a2_;
    for (int k = 0; k < 3; ++k) stress[k] += lt + two_mu * dstrain[k];
    for (int k = 3; k < N; ++k) stress[k] += two_mu * dstrain[k];
    const Surfaces f = surfaces(st);
    if (surely_elastic<N>(stress, f)) [[likely]] {
      if (st.mode & (shear_now | tension_now)) st.mode &= std::uint8_t(~(shear_now | tension_now));
      return 0;
    }
    return plastic_return<N>(stress, st, f.C, f.sigma_t, f.n_phi, f.n_psi, f.root);
  }

  /// Whether update() at this stress (no further increment) would leave the cheap elastic test
  /// for the principal-stress return: a point on or near a surface, whose step costs several
  /// times an elastic one in 3D even where it stays elastic (what the ranks' balance weighs).
  template <int N>
  [[nodiscard]] bool takes_return(const VoigtN<N>& stress, const State& st) const {
    return !surely_elastic<N>(stress, surfaces(st));
  }

 private:
  /// What the surfaces of a state are made of: the friction and dilation factors (or their
  /// tables at the plastic shear strain) and the current strengths, σ_t the tension plane.
  struct Surfaces {
    Real n_phi, n_psi, tan_phi, root, C, sigma_t;
  };
  [[nodiscard]] Surfaces surfaces(const State& st) const {
    Real n_phi = n_phi_, n_psi = n_psi_, tan_phi = tan_phi_, root = root_n_phi_;
    if (has_angle_tables_) [[unlikely]] {
      if (!p_.friction_table.empty()) {
        const Real phi = radians(p_.friction_table(st.e_ps));
        n_phi = (1 + std::sin(phi)) / (1 - std::sin(phi));
        tan_phi = std::tan(phi);
        root = std::sqrt(n_phi);
      }
      if (!p_.dilation_table.empty()) {
        const Real psi = radians(p_.dilation_table(st.e_ps));
        n_psi = (1 + std::sin(psi)) / (1 - std::sin(psi));
      }
    }
    const Real C = cohesion(st), T = tensile_strength(st);
    const Real sigma_t = tan_phi > 0 && C < T * tan_phi ? C / tan_phi : T;
    return {n_phi, n_psi, tan_phi, root, C, sigma_t};
  }
  /// Most points stay elastic: bound σ1 from below and σ3 from above cheaply (2D: the exact
  /// in-plane values; 3D: Gershgorin discs); true when no surface can be reached, so that the
  /// stress need not be decomposed.
  template <int N>
  [[nodiscard]] static bool surely_elastic(const VoigtN<N>& stress, const Surfaces& f) {
    Real lo, hi;
    if constexpr (N == 4) {
      const Real half = 0.5 * (stress[0] - stress[1]), r = std::sqrt(half * half + stress[3] * stress[3]);
      const Real mean = 0.5 * (stress[0] + stress[1]);
      lo = std::min(mean - r, stress[2]);
      hi = std::max(mean + r, stress[2]);
    } else {
      const Real r0 = std::abs(stress[3]) + std::abs(stress[5]), r1 = std::abs(stress[3]) + std::abs(stress[4]),
                 r2 = std::abs(stress[4]) + std::abs(stress[5]);
      lo = std::min({stress[0] - r0, stress[1] - r1, stress[2] - r2});
      hi = std::max({stress[0] + r0, stress[1] + r1, stress[2] + r2});
    }
    return lo - hi * f.n_phi + 2 * f.C * f.root >= 0 && hi <= f.sigma_t;
  }

  /// The principal-stress return of a trial stress that may violate a surface (out of line:
  /// the elastic path above stays small enough to inline into the element loop).
  template <int N>
  [[gnu::noinline]] Real plastic_return(VoigtN<N>& stress, State& st, Real C, Real sigma_t, Real n_phi, Real n_psi,
                                        Real root) const {
    st.mode &= std::uint8_t(~(shear_now | tension_now));
    PrincipalStress<N> ps = principal_stress<N>(stress);
    std::array<Real, 3> s = ps.value;
    const Real fs = s[0] - s[2] * n_phi + 2 * C * root;
    const bool shear_violated = fs < 0, tension_violated = s[2] > sigma_t;
    if (!shear_violated && !tension_violated) return 0;

    // plastic strain increments in the principal axes, of the shear and of the tension flow
    std::array<Real, 3> d_shear{}, d_tension{};
    const std::array<Real, 3> trial = s;
    const Real alpha_p = std::sqrt(1 + n_phi * n_phi) + n_phi;
    const Real sigma_p = sigma_t * n_phi - 2 * C * root;
    const Real h = s[2] - sigma_t + alpha_p * (s[0] - sigma_p);
    if (shear_violated && (!tension_violated || h <= 0)) {
      shear_correction(s, d_shear, fs, n_phi, n_psi);
      if (s[2] > sigma_t) {  // past the tension plane: return to both surfaces from the trial
        s = trial;
        d_shear = {};
        corner_correction(s, d_shear, d_tension, C, sigma_t, n_phi, n_psi);
      }
    } else {
      tension_correction(s, d_tension, sigma_t);
      if (s[0] - s[2] * n_phi + 2 * C * root < -1e-12 * (std::abs(s[0]) + std::abs(C))) {
        s = trial;
        d_tension = {};
        corner_correction(s, d_shear, d_tension, C, sigma_t, n_phi, n_psi);
      }
    }
    rebuild_from_principal<N>(stress, ps, s);

    // softening measures (FLAC's e^ps of the shear flow; e^pt the tensile strain) and the work
    const bool shear = d_shear[0] != 0, tension = d_tension[0] != 0 || d_tension[1] != 0 || d_tension[2] != 0;
    const Real dm = (d_shear[0] + d_shear[2]) / 3;
    st.e_ps += std::sqrt(0.5 * ((d_shear[0] - dm) * (d_shear[0] - dm) + dm * dm + (d_shear[2] - dm) * (d_shear[2] - dm)));
    st.e_pt += d_tension[0] + d_tension[1] + d_tension[2];
    st.mode |= std::uint8_t((shear ? shear_now | yielded_shear : 0) | (tension ? tension_now | yielded_tension : 0));
    if (st.e_ps >= st.shear_limit || st.e_pt >= st.tensile_limit) st.mode |= limit_reached;
    Real work = 0;
    for (int i = 0; i < 3; ++i) work += s[std::size_t(i)] * (d_shear[std::size_t(i)] + d_tension[std::size_t(i)]);
    return work;
  }

 public:
  /// ½ σ : C⁻¹ : σ (the elastic energy; the plastic part is dissipated).
  template <int N>
  [[nodiscard]] Real strain_energy_density(const VoigtN<N>& s, const State&) const {
    Real shear2 = 0;
    for (int k = 3; k < N; ++k) shear2 += s[k] * s[k];
    const Real nu = p_.poisson_ratio;
    return ((s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) - 2 * nu * (s[0] * s[1] + s[1] * s[2] + s[2] * s[0]) +
            2 * (1 + nu) * shear2) /
           (2 * p_.young_modulus);
  }

  [[nodiscard]] Real state_field(const State& s, int k) const {
    switch (k) {
      case 0: return s.e_ps;
      case 1: return s.e_pt;
      case 2: return cohesion(s);
      case 3: return tensile_strength(s);
      default: return Real(s.mode);
    }
  }
  [[nodiscard]] bool reached_limit(const State& s) const { return (s.mode & limit_reached) != 0; }

 private:
  static Real radians(Real deg) { return deg * std::numbers::pi / 180; }

  /// λ^s = f^s / [(α1 − α2 N_ψ) − (α2 − α1 N_ψ) N_φ]; Δε^p = (λ^s, 0, −λ^s N_ψ).
  void shear_correction(std::array<Real, 3>& s, std::array<Real, 3>& d_shear, Real fs, Real n_phi, Real n_psi) const {
    const Real ls = fs / ((a1_ - a2_ * n_psi) - (a2_ - a1_ * n_psi) * n_phi);
    s[0] -= ls * (a1_ - a2_ * n_psi);
    s[1] -= ls * a2_ * (1 - n_psi);
    s[2] -= ls * (a2_ - a1_ * n_psi);
    d_shear = {ls, 0, -ls * n_psi};
  }

  /// σ3 to σ^t; then σ2 and σ1 too when they exceed it (two- and three-axis tension, the apex).
  void tension_correction(std::array<Real, 3>& s, std::array<Real, 3>& d_tension, Real sigma_t) const {
    const std::array<Real, 3> trial = s;
    const Real l3 = (sigma_t - trial[2]) / a1_;
    s = {trial[0] + l3 * a2_, trial[1] + l3 * a2_, sigma_t};
    std::array<Real, 3> lambda{0, 0, l3};
    if (s[1] > sigma_t) {  // two-axis: σ2 = σ3 = σ^t
      const Real r2 = sigma_t - trial[1], r3 = sigma_t - trial[2], det = a1_ * a1_ - a2_ * a2_;
      lambda = {0, (a1_ * r2 - a2_ * r3) / det, (a1_ * r3 - a2_ * r2) / det};
      s = {trial[0] + a2_ * (lambda[1] + lambda[2]), sigma_t, sigma_t};
      if (s[0] > sigma_t) {  // three-axis: the tension apex, σ1 = σ2 = σ3 = σ^t
        // (α1 − α2) λ_i + α2 Σλ = σ^t − σ_i^I
        Real sum_r = 0;
        for (int i = 0; i < 3; ++i) sum_r += sigma_t - trial[std::size_t(i)];
        const Real sum_l = sum_r / (a1_ + 2 * a2_);
        for (int i = 0; i < 3; ++i) lambda[std::size_t(i)] = (sigma_t - trial[std::size_t(i)] - a2_ * sum_l) / (a1_ - a2_);
        s = {sigma_t, sigma_t, sigma_t};
      }
    }
    for (int i = 0; i < 3; ++i) d_tension[std::size_t(i)] = -lambda[std::size_t(i)];
  }

  /// Both surfaces at once (the corner of the shear cone and the tension plane), from the trial:
  /// σ1 = σ1ᴵ − λs (α1 − α2 N_ψ) + λt α2, σ3 = σ3ᴵ − λs (α2 − α1 N_ψ) + λt α1, with f^s = 0, σ3 = σ^t.
  void corner_correction(std::array<Real, 3>& s, std::array<Real, 3>& d_shear, std::array<Real, 3>& d_tension, Real C,
                         Real sigma_t, Real n_phi, Real n_psi) const {
    const Real c11 = a1_ - a2_ * n_psi, c31 = a2_ - a1_ * n_psi;
    // unknowns λs, λt:  (−c11 + n_phi c31) λs + (a2 − n_phi a1) λt = −(σ1ᴵ − n_phi σ3ᴵ + 2C√N_φ)
    //                   −c31 λs + a1 λt = σ^t − σ3ᴵ
    const Real fs = s[0] - n_phi * s[2] + 2 * C * std::sqrt(n_phi);
    const Real m11 = -c11 + n_phi * c31, m12 = a2_ - n_phi * a1_, m21 = -c31, m22 = a1_;
    const Real r1 = -fs, r2 = sigma_t - s[2], det = m11 * m22 - m12 * m21;
    const Real ls = (r1 * m22 - m12 * r2) / det, lt = (m11 * r2 - m21 * r1) / det;
    s[0] += -ls * c11 + lt * a2_;
    s[1] += -ls * a2_ * (1 - n_psi) + lt * a2_;
    s[2] += -ls * c31 + lt * a1_;
    d_shear = {ls, 0, -ls * n_psi};
    d_tension = {0, 0, -lt};
  }

  Parameters p_;
  bool has_angle_tables_ = false, has_strength_tables_ = false;
  ElasticModuli moduli_;
  Real a1_ = 0, a2_ = 0, n_phi_ = 1, n_psi_ = 1, tan_phi_ = 0, root_n_phi_ = 1;
};

static_assert(Material<MohrCoulombSoftening, 2> && Material<MohrCoulombSoftening, 3>);

}  // namespace femdem
