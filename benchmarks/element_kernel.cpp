// The element kernel (Eq. 1) and the node update, bare and inside the Simulator.
//
//   BM_ElementStep<Shape>/N        the full step by hand: node update (central differences)
//                                  then the element pass (gather, Eq. 1, scatter of forces)
//   BM_ElementStepRandomOrder<..>  the same with nodes and elements numbered at random
//   BM_SimulatorStep<Shape>/N      Simulator::step() on the same mesh (no BCs, no damping):
//                                  what a scene pays on top of the kernel
//   BM_ElementStep<Shape, MohrCoulomb>/N   the bare step with the softening Mohr–Coulomb in a
//                                  driven uniaxial compression, a fifth of the elements yielding
//                                  in every step (counter yielding_share); MohrCoulombInside: all
//                                  elastic, the price of the yield check alone
//   BM_ElementStepPerElement<Tet4>  the bare step through the per-element kernel (element_step),
//                                  which the batched Tet4 kernel (fem/tet4_batch.hpp) replaced
//   BM_ElementStep<Hex8R>          the one-point hexahedron with its hourglass stiffness
//                                  (fem/hex8_reduced.hpp), the default solid of explicit codes
//   BM_ReferenceCST/N              the yardstick: the plainest explicit CST loop (small strain,
//                                  no rotation, B from the current positions, linear elastic
//                                  plane strain) with the same node update, on the Tri3 mesh of
//                                  N elements; kernels are quoted against it, measured in the
//                                  same run (docs/performance.md)
//
// items_per_second = element-steps per second (one thread).
#include <femdem/femdem.hpp>
#include <femdem/material/mohr_coulomb_softening.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

using namespace femdem;

namespace {

template <ElementShape S>
Mesh<S::dim> make_mesh(Index n_elements) {
  if constexpr (S::dim == 2) {
    const Index n = std::max<Index>(1, Index(std::lround(std::sqrt(n_elements / (std::is_same_v<S, Tri3> ? 2.0 : 1.0)))));
    return structured_rectangle({1, 1}, n, n, std::is_same_v<S, Tri3> ? CellShape::triangle : CellShape::quad);
  } else {
    const Index n = std::max<Index>(1, Index(std::lround(std::cbrt(n_elements / (std::is_same_v<S, Tet4> ? 6.0 : 1.0)))));
    Mesh<3> m = structured_box({1, 1, 1}, n, n, n, std::is_same_v<S, Tet4> ? CellShape::tet : CellShape::hex);
    if constexpr (std::is_same_v<S, Hex8R>) m.set_hex_integration(HexIntegration::reduced);
    return m;
  }
}

/// The same mesh with nodes and elements numbered at random (what an unsorted mesh file gives).
template <int Dim>
Mesh<Dim> shuffled(const Mesh<Dim>& m) {
  std::mt19937 rng(1);
  std::vector<Index> node_order(std::size_t(m.n_nodes())), new_id(std::size_t(m.n_nodes()));
  std::iota(node_order.begin(), node_order.end(), 0);
  std::shuffle(node_order.begin(), node_order.end(), rng);
  MeshBuilder<Dim> b;
  for (Index i = 0; i < m.n_nodes(); ++i) {
    new_id[std::size_t(node_order[std::size_t(i)])] = i;
    b.add_node(m.reference_position(NodeId(node_order[std::size_t(i)])));
  }
  std::vector<Index> elements(std::size_t(m.n_elements()));
  std::iota(elements.begin(), elements.end(), 0);
  std::shuffle(elements.begin(), elements.end(), rng);
  for (Index e : elements) {
    std::vector<Index> nodes;
    for (NodeId n : m.element_nodes(ElementId(e))) nodes.push_back(new_id[std::size_t(n.value)]);
    const int type = m.shape_name(ElementId(e)) == "Tri3" ? 2 : (m.shape_name(ElementId(e)) == "Quad4" ? 3 : (m.shape_name(ElementId(e)) == "Tet4" ? 4 : 5));
    b.add_to_group("body", b.add_element_nodes(type, nodes));
  }
  return b.build(false);
}

template <int Dim>
Vec<Dim> small_random_velocity(std::mt19937& rng) {
  std::uniform_real_distribution<Real> u(-1e-3, 1e-3);
  Vec<Dim> v;
  for (int k = 0; k < Dim; ++k) v[k] = u(rng);
  return v;
}

/// Linear elastic, nodes free, started with small random velocities (every mode excited).
struct Elastic {
  static LinearElastic material() { return {2700, 30e9, 0.25}; }
};

/// The seed's rock. Every node is driven (infinite mass) in a homogeneous uniaxial compression,
/// the lateral stress staying zero; a fifth of the elements start on the shear surface (at the
/// UCS) and yield, softening, in every step, the rest at half the UCS stay elastic.
struct MohrCoulomb {
  static MohrCoulombSoftening material() {
    MohrCoulombSoftening::Parameters p;
    p.density = 2700, p.young_modulus = 30e9, p.poisson_ratio = 0.25, p.cohesion = 3e6, p.tensile_strength = 1e6;
    p.friction_angle = 40, p.dilation_angle = 10, p.shear_strain_limit = 0.01, p.tensile_strain_limit = 0.001;
    return MohrCoulombSoftening(p);
  }
  static constexpr Real yielding_share = 0.2;
  static constexpr Real strain_per_step = 1e-8;
};
/// The same with every element inside the surface: the price of the yield check alone.
struct MohrCoulombInside : MohrCoulomb {
  static constexpr Real yielding_share = 0;
};

/// The full step written by hand from the library's kernels.
template <ElementShape S, class Model = Elastic, bool PerElement = false>
void run_bare(benchmark::State& state, const Mesh<S::dim>& mesh) {
  constexpr int Dim = S::dim;
  constexpr auto P = Dim == 2 ? fem::PlaneMode::plane_strain : fem::PlaneMode::solid;
  const auto mat = Model::material();
  using M = std::decay_t<decltype(mat)>;
  const auto& block = mesh.template block<S>();
  const std::size_t nd = std::size_t(mesh.n_nodes()) * Dim;
  std::vector<Real> x = mesh.reference_positions(), u(nd, 0), v(nd), f_int(nd, 0), f_ext(nd, 0), mass(std::size_t(mesh.n_nodes()), 0),
                    inv_mass(nd);
  std::mt19937 rng(3);
  Real dt = infinity;
  for (Index e = 0; e < block.size(); ++e) {
    Eigen::Matrix<Real, Dim, S::n_nodes> xe;
    for (int a = 0; a < S::n_nodes; ++a) xe.col(a) = mesh.reference_position(NodeId(block.nodes(e)[a]));
    const auto me = fem::lumped_mass<S, Dim>(xe, mat.density(), 1);
    for (int a = 0; a < S::n_nodes; ++a) mass[std::size_t(block.nodes(e)[a])] += me[a];
    dt = std::min(dt, 2 / std::sqrt(time::element_max_eigenvalue<S, Dim>(xe, mat.elastic_moduli(), mat.density(), false)));
  }
  dt *= 0.5;
  fem::BlockState<S, M> bs;
  bs.stress.assign(std::size_t(block.size()) * S::n_points * voigt_size<Dim>, 0);
  bs.material.assign(std::size_t(block.size()), 0);
  if constexpr (fem::BlockState<S, M>::has_hourglass) {
    bs.hourglass.assign(std::size_t(block.size()) * fem::hex8r::n_hourglass, 0);
    for (Index e = 0; e < block.size(); ++e) {
      Eigen::Matrix<Real, Dim, S::n_nodes> xe;
      for (int a = 0; a < S::n_nodes; ++a) xe.col(a) = mesh.reference_position(NodeId(block.nodes(e)[a]));
      bs.hourglass_stiffness.push_back(fem::hex8r::hourglass_stiffness(xe, mat.elastic_moduli(), default_hourglass_coefficient));
    }
  }
  Index n_on_surface = 0;
  if constexpr (M::is_elastic) {
    for (std::size_t d = 0; d < nd; d += Dim) {
      const Vec<Dim> w = small_random_velocity<Dim>(rng);
      for (int k = 0; k < Dim; ++k) v[d + k] = w[k];
    }
    for (std::size_t i = 0; i < mass.size(); ++i)
      for (int k = 0; k < Dim; ++k) inv_mass[i * Dim + k] = 1 / mass[i];
  } else {
    // v = ε̇ (r x, −y, r z): lateral strain ratio r = ν/(1−ν) in plane strain, ν in 3D keeps σxx = σzz = 0
    const Real rate = Model::strain_per_step / dt, nu = 0.25, r = Dim == 2 ? nu / (1 - nu) : nu;
    for (std::size_t d = 0; d < nd; d += Dim) {
      v[d] = rate * r * x[d];
      v[d + 1] = -rate * x[d + 1];
      if constexpr (Dim == 3) v[d + 2] = rate * r * x[d + 2];
    }
    bs.state.assign(std::size_t(block.size()) * S::n_points, mat.initial_state({0.01}));
    const Real ucs = mat.unconfined_strength();
    std::bernoulli_distribution on_surface(Model::yielding_share);
    for (Index e = 0; e < block.size(); ++e) {
      const bool yields = on_surface(rng);
      n_on_surface += yields;
      for (int g = 0; g < S::n_points; ++g) {
        Real* s = bs.stress.data() + (std::size_t(e) * S::n_points + std::size_t(g)) * voigt_size<Dim>;
        s[1] = -(yields ? 1.0 : 0.5) * ucs;  // σyy, σxx = 0
        if constexpr (Dim == 2) s[2] = nu * s[1];  // plane strain σzz
      }
    }
  }
  const NodeView na{x, u, v, f_int, f_ext, mass, inv_mass};
  const NodeView& ea = na;
  Real plastic_work = 0;
  for (auto _ : state) {
    const auto sums = time::update_nodes<Dim>(mesh.n_nodes(), na, dt, dt, NoDamping{}, 1);
    const auto r = [&] {
      if constexpr (PerElement)
        return fem::element_pass_per_element<S, Dim, P, false>(block.first, block.size(), block.connectivity.data(),
                                                               mesh.alive_flags().data(), bs, &mat, ea, dt, 1.0, 1, nullptr);
      else
        return fem::element_pass<S, Dim, P, false>(block.first, block.size(), block.connectivity.data(),
                                                   mesh.alive_flags().data(), bs, &mat, ea, dt, 1.0, 1, nullptr);
    }();
    benchmark::DoNotOptimize(sums);
    benchmark::DoNotOptimize(r);
    plastic_work += r.plastic_work.value();
  }
  state.SetItemsProcessed(state.iterations() * block.size());
  state.counters["elements"] = double(block.size());
  if constexpr (!M::is_elastic) {
    // the share of elements whose last step took the plastic path
    Index yielding = 0;
    for (Index e = 0; e < block.size(); ++e)
      yielding += (bs.state[std::size_t(e) * S::n_points].mode & MohrCoulombSoftening::shear_now) != 0;
    state.counters["yielding_share"] = double(yielding) / double(block.size());
    state.counters["started_on_surface"] = double(n_on_surface) / double(block.size());
    state.counters["plastic_work_J"] = plastic_work;
  }
}

template <ElementShape S, class Model = Elastic>
void BM_ElementStep(benchmark::State& state) {
  run_bare<S, Model>(state, make_mesh<S>(Index(state.range(0))));
}

/// The same through the per-element kernel (element_step): what the batched Tet4 kernel replaced.
template <ElementShape S, class Model = Elastic>
void BM_ElementStepPerElement(benchmark::State& state) {
  run_bare<S, Model, true>(state, make_mesh<S>(Index(state.range(0))));
}

template <ElementShape S>
void BM_ElementStepRandomOrder(benchmark::State& state) {
  run_bare<S>(state, shuffled<S::dim>(make_mesh<S>(Index(state.range(0)))));
}

template <ElementShape S>
void BM_SimulatorStep(benchmark::State& state) {
  constexpr int Dim = S::dim;
  Simulator<Dim, LinearElastic> sim(make_mesh<S>(Index(state.range(0))));
  sim.set_material("body", LinearElastic(2700, 30e9, 0.25));
  auto rng = std::make_shared<std::mt19937>(3);
  sim.set_initial_velocity([rng](const Vec<Dim>&) { return small_random_velocity<Dim>(*rng); });
  sim.use_automatic_time_step(0.5);
  sim.prepare();
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(state.iterations() * sim.mesh().n_elements());
  state.counters["elements"] = double(sim.mesh().n_elements());
}


/// The yardstick: the plainest explicit constant-strain-triangle step a textbook code would
/// write — node update, then per triangle B from the current positions, Δε = B Δu, σ += D Δε,
/// f = Bᵀ σ A — with none of femdem's large-rotation or material machinery.
void BM_ReferenceCST(benchmark::State& state) {
  const Mesh<2> mesh = make_mesh<Tri3>(Index(state.range(0)));
  const auto& block = mesh.block<Tri3>();
  const LinearElastic mat = Elastic::material();
  const ElasticModuli em = mat.elastic_moduli();
  const Real lambda = em.lame(), two_g = em.p_wave() - em.lame();
  const std::size_t nd = std::size_t(mesh.n_nodes()) * 2;
  std::vector<Real> x = mesh.reference_positions(), u(nd, 0), v(nd), f_int(nd, 0), f_ext(nd, 0), mass(std::size_t(mesh.n_nodes()), 0),
                    inv_mass(nd), stress(std::size_t(block.size()) * 3, 0);
  Real dt = infinity;
  for (Index e = 0; e < block.size(); ++e) {
    Eigen::Matrix<Real, 2, 3> xe;
    for (int a = 0; a < 3; ++a) xe.col(a) = mesh.reference_position(NodeId(block.nodes(e)[a]));
    const auto me = fem::lumped_mass<Tri3, 2>(xe, mat.density(), 1);
    for (int a = 0; a < 3; ++a) mass[std::size_t(block.nodes(e)[a])] += me[a];
    dt = std::min(dt, 2 / std::sqrt(time::element_max_eigenvalue<Tri3, 2>(xe, em, mat.density(), false)));
  }
  dt *= 0.5;
  std::mt19937 rng(3);
  for (std::size_t d = 0; d < nd; d += 2) {
    const Vec<2> w = small_random_velocity<2>(rng);
    v[d] = w[0], v[d + 1] = w[1];
  }
  for (std::size_t i = 0; i < mass.size(); ++i) inv_mass[2 * i] = inv_mass[2 * i + 1] = 1 / mass[i];
  const NodeView na{x, u, v, f_int, f_ext, mass, inv_mass};
  const Index* conn = block.connectivity.data();
  for (auto _ : state) {
    const auto sums = time::update_nodes<2>(mesh.n_nodes(), na, dt, dt, NoDamping{}, 1);
    benchmark::DoNotOptimize(sums);
    for (Index e = 0; e < block.size(); ++e) {
      const Index* n = conn + 3 * e;
      const Real x0 = x[2 * n[0]], y0 = x[2 * n[0] + 1], x1 = x[2 * n[1]], y1 = x[2 * n[1] + 1], x2 = x[2 * n[2]], y2 = x[2 * n[2] + 1];
      const Real b[3] = {y1 - y2, y2 - y0, y0 - y1}, c[3] = {x2 - x1, x0 - x2, x1 - x0};
      const Real two_area = x0 * b[0] + x1 * b[1] + x2 * b[2], inv = 1 / two_area;
      Real exx = 0, eyy = 0, gxy = 0;
      for (int a = 0; a < 3; ++a) {
        const Real ux = dt * v[2 * n[a]], uy = dt * v[2 * n[a] + 1];
        exx += b[a] * ux, eyy += c[a] * uy, gxy += c[a] * ux + b[a] * uy;
      }
      exx *= inv, eyy *= inv, gxy *= inv;
      Real* s = stress.data() + 3 * e;
      const Real tr = lambda * (exx + eyy);
      s[0] += tr + two_g * exx, s[1] += tr + two_g * eyy, s[2] += 0.5 * two_g * gxy;
      for (int a = 0; a < 3; ++a) {  // f = Bᵀ σ A = ½ (b σxx + c σxy, c σyy + b σxy)
        f_int[2 * n[a]] += 0.5 * (b[a] * s[0] + c[a] * s[2]);
        f_int[2 * n[a] + 1] += 0.5 * (c[a] * s[1] + b[a] * s[2]);
      }
    }
  }
  state.SetItemsProcessed(state.iterations() * block.size());
  state.counters["elements"] = double(block.size());
}

}  // namespace

BENCHMARK(BM_ReferenceCST)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ElementStep, Tri3)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_SimulatorStep, Tri3)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ElementStep, Tri3, MohrCoulomb)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ElementStep, Tri3, MohrCoulombInside)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ElementStepRandomOrder, Tri3)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ElementStep, Tet4)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ElementStep, Tet4, MohrCoulomb)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ElementStepPerElement, Tet4)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ElementStepPerElement, Tet4, MohrCoulomb)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_SimulatorStep, Tet4)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ElementStepRandomOrder, Tet4)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ElementStep, Quad4)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ElementStep, Hex8)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ElementStep, Hex8R)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ElementStep, Hex8R, MohrCoulomb)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_SimulatorStep, Hex8R)->Arg(100000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
