#pragma once
/// \file fem/solid.hpp
/// Solid<Dim, Material>: the finite-element half of a model — the material sets, each element's
/// material and its Gauss-point stresses and states (one BlockState per element shape), the
/// element pass with its deterministic force gather, masses, strain energy and the stress and
/// state queries. The mesh (topology, alive flags) and the nodes are passed in: the Simulator
/// owns them, conversion changes them.
#include "femdem/core/error.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/fem/element_ranks.hpp"
#include "femdem/fem/internal_force.hpp"
#include "femdem/fem/mass.hpp"
#include "femdem/fem/node_set.hpp"
#include "femdem/material/concepts.hpp"
#include "femdem/mesh/mesh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

namespace femdem {

/// How a Solid integrates: the 2D plane mode and thickness, the threads of its loops, and the
/// hourglass coefficient ε of its one-point hexahedra (Hex8R: κ = ε (λ + 2μ) V b·b / 3).
struct SolidSettings {
  Plane plane = Plane::strain;
  Real thickness = 1;
  int threads = 1;
  Real hourglass = default_hourglass_coefficient;
};

template <int Dim, class Material>
class Solid {
  template <class Tuple>
  struct StatesOf;
  template <class... S>
  struct StatesOf<std::tuple<S...>> {
    using type = std::tuple<fem::BlockState<S, Material>...>;
  };
  static constexpr std::uint16_t unassigned = 0xffff;

 public:
  using Blocks = typename StatesOf<typename Mesh<Dim>::Shapes>::type;
  template <ElementShape S>
  using Corners = Eigen::Matrix<Real, Dim, S::n_nodes>;

  Solid(const Mesh<Dim>& mesh, SolidSettings settings) : settings_(settings) {
    element_material_.assign(std::size_t(mesh.n_elements()), unassigned);
  }

  [[nodiscard]] const SolidSettings& settings() const { return settings_; }
  [[nodiscard]] const std::vector<Material>& materials() const { return materials_; }

  /// Gives the elements of a group this material (a later call on an element overrides).
  void set_material(const Mesh<Dim>& mesh, std::string_view group, const Material& material) {
    if (materials_.size() >= unassigned)
      throw InputError("set_material", "too many materials", "use at most 65535 material sets");
    const Group& g = mesh.group(group);
    if (g.elements.empty())
      throw InputError(mesh.source(), fmt::format("group '{}' has no elements to take a material", group),
                       "a material goes on a physical surface (2D) or volume (3D) group");
    materials_.push_back(material);
    for (ElementId e : g.elements) element_material_[std::size_t(e.value)] = std::uint16_t(materials_.size() - 1);
  }

  /// Gravity does not act on the elements of this group; their mass and inertia stay.
  void set_weightless(const Mesh<Dim>& mesh, std::string_view group) {
    const Group& g = mesh.group(group);
    if (g.elements.empty())
      throw InputError(mesh.source(), fmt::format("group '{}' has no elements to make weightless", group),
                       "name a physical surface (2D) or volume (3D) group");
    weightless_.resize(std::size_t(mesh.n_elements()), 0);
    for (ElementId e : g.elements) weightless_[std::size_t(e.value)] = 1;
  }
  [[nodiscard]] bool weightless(ElementId e) const { return !weightless_.empty() && weightless_[std::size_t(e.value)] != 0; }

  /// Refuses an element without a material, naming it and the mesh's groups.
  void check_materials(const Mesh<Dim>& mesh) const {
    for (Index e = 0; e < mesh.n_elements(); ++e)
      if (element_material_[std::size_t(e)] == unassigned) {
        const std::string groups = mesh.group_names();
        throw InputError(mesh.describe(ElementId(e)), "has no material",
                         "give every element group a material (set_material / [[material]]); groups: " +
                             (groups.empty() ? std::string("(none)") : groups));
      }
  }

  // ------------------------------------------------------------------ block access --------
  /// Calls f(block, block_state) for each element shape of the mesh, in id order.
  template <class F>
  void for_each_block(const Mesh<Dim>& mesh, F&& f) const {
    each_block(*this, mesh, f, std::make_index_sequence<std::tuple_size_v<typename Mesh<Dim>::Shapes>>{});
  }
  template <class F>
  void for_each_block_mut(const Mesh<Dim>& mesh, F&& f) {
    each_block(*this, mesh, f, std::make_index_sequence<std::tuple_size_v<typename Mesh<Dim>::Shapes>>{});
  }
  /// Calls f(block, block_state, local index) for the block holding element e.
  template <class F>
  void with_element(const Mesh<Dim>& mesh, ElementId e, F&& f) const {
    for_each_block(mesh, [&](const auto& b, const auto& bs) {
      if (e.value >= b.first && e.value < b.first + b.size()) f(b, bs, e.value - b.first);
    });
  }
  template <class F>
  void with_element_mut(const Mesh<Dim>& mesh, ElementId e, F&& f) {
    for_each_block_mut(mesh, [&](const auto& b, auto& bs) {
      if (e.value >= b.first && e.value < b.first + b.size()) f(b, bs, e.value - b.first);
    });
  }
  template <ElementShape S>
  [[nodiscard]] static Corners<S> gather(const std::vector<Real>& field, const Index* nodes) {
    Corners<S> m;
    for (int a = 0; a < S::n_nodes; ++a)
      for (int k = 0; k < Dim; ++k) m(k, a) = field[std::size_t(nodes[a]) * Dim + k];
    return m;
  }
  template <class BS>
  [[nodiscard]] const Material& material_of(const BS& bs, Index local) const {
    return materials_[bs.material[std::size_t(local)]];
  }

  // ----------------------------------------------------------------------- set-up --------
  /// Stresses zero, material states initial, the force buffer of a threaded pass.
  void allocate(const Mesh<Dim>& mesh) {
    for_each_block_mut(mesh, [&](const auto& b, auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      const std::size_t np = std::size_t(b.size()) * S::n_points;
      bs.stress.assign(np * voigt_size<Dim>, 0);
      bs.material.resize(std::size_t(b.size()));
      for (Index e = 0; e < b.size(); ++e) bs.material[std::size_t(e)] = element_material_[std::size_t(b.first + e)];
      if constexpr (std::decay_t<decltype(bs)>::stores_state) {
        bs.state.resize(np);
        for (Index e = 0; e < b.size(); ++e) {
          const Real V = element_volume<S, Dim>(gather<S>(mesh.reference_positions(), b.nodes(e)), 1);
          const PointInfo info{std::pow(V / ShapeTables<S>::unit_edge_measure, 1.0 / Dim), b.first + e};
          const auto st = materials_[bs.material[std::size_t(e)]].initial_state(info);
          for (int g = 0; g < S::n_points; ++g) bs.state[std::size_t(e) * S::n_points + std::size_t(g)] = st;
        }
      }
      if constexpr (std::decay_t<decltype(bs)>::has_hourglass) {
        bs.hourglass.assign(std::size_t(b.size()) * fem::hex8r::n_hourglass, 0);
        bs.hourglass_stiffness.resize(std::size_t(b.size()));
        for (Index e = 0; e < b.size(); ++e)
          bs.hourglass_stiffness[std::size_t(e)] = fem::hex8r::hourglass_stiffness(
              gather<S>(mesh.reference_positions(), b.nodes(e)), materials_[bs.material[std::size_t(e)]].elastic_moduli(),
              settings_.hourglass);
      }
    });
    fit_force_buffer(mesh);
  }

  /// The force buffer and the gather (with the ranks' exchange) for this process's threads and
  /// ranks and the mesh's alive elements. After a checkpoint is read: it may come from a run of
  /// other threads or ranks, and the buffer only carries values within a pass.
  void fit_force_buffer(const Mesh<Dim>& mesh) {
    if (!buffered()) return element_forces_.clear();
    std::size_t slots = 0;
    mesh.for_each_block([&](const auto& b) { slots += std::size_t(b.size()) * std::decay_t<decltype(b)>::Shape::n_nodes * Dim; });
    element_forces_.assign(slots, 0);
    build_gather(mesh);
  }

  /// Spreads the element pass over the communicator's ranks: element e is computed by rank
  /// owner[e] (fem/element_ranks.hpp). Before allocate().
  void distribute(const parallel::Communicator& comm, std::vector<int> owner) { ranks_ = fem::ElementRanks(comm, std::move(owner)); }
  [[nodiscard]] const fem::ElementRanks& ranks() const { return ranks_; }
  /// On ranks: the nodes every rank reads in a step (fem::ElementRanks::watch()).
  void watch_nodes(std::vector<std::uint8_t> watched) {
    if (ranks_.distributed()) ranks_.template watch<Dim>(std::move(watched));
  }
  /// Per element: whether this process computes it (alive, and on ranks its own).
  [[nodiscard]] const std::uint8_t* computed_here(const Mesh<Dim>& mesh) const {
    return ranks_.distributed() ? ranks_.active() : mesh.alive_flags().data();
  }
  /// Whether element forces go through the buffer and the gather (threads or ranks).
  [[nodiscard]] bool buffered() const { return settings_.threads > 1 || ranks_.distributed(); }
  /// The element-force buffer's length (Dim values per corner of every element, alive or not,
  /// blocks in order); 0 where the forces are not buffered.
  [[nodiscard]] std::size_t force_buffer_size() const { return element_forces_.size(); }
  /// The gather of one process on threads — node i's corners are slots[offsets[i] ..
  /// offsets[i + 1]), offsets into a buffer laid out as the element forces (Dim values per
  /// corner), in ascending element id — for the sums over a node's elements in the serial
  /// loop's order (the stable step's); null where the forces are not gathered or on ranks.
  [[nodiscard]] const fem::ForceGather* corner_gather(const Mesh<Dim>& mesh) const {
    return settings_.threads > 1 && !ranks_.distributed() && gather_.offsets.size() == std::size_t(mesh.n_nodes()) + 1
               ? &gather_ : nullptr;
  }

  /// node -> (element force slot) in ascending element id, for the threaded pass's gather (and
  /// the ranks' exchange).
  void build_gather(const Mesh<Dim>& mesh) {
    if (!buffered()) return;
    // a counting sort by node of the alive elements' corners, visited in ascending element id
    // (blocks in order): each node's slots stay in that order, in O(corners) — it runs after
    // every conversion
    auto for_each_corner = [&](auto&& f) {
      std::int64_t offset = 0;
      mesh.for_each_block([&](const auto& b) {
        using S = typename std::decay_t<decltype(b)>::Shape;
        for (Index e = 0; e < b.size(); ++e)
          if (mesh.alive(ElementId(b.first + e)))
            for (int a = 0; a < S::n_nodes; ++a) f(b.nodes(e)[a], offset + (std::int64_t(e) * S::n_nodes + a) * Dim, b.first + e);
        offset += std::int64_t(b.size()) * S::n_nodes * Dim;
      });
    };
    gather_.offsets.assign(std::size_t(mesh.n_nodes()) + 1, 0);
    for_each_corner([&](Index node, std::int64_t, Index) { ++gather_.offsets[std::size_t(node) + 1]; });
    for (std::size_t i = 1; i < gather_.offsets.size(); ++i) gather_.offsets[i] += gather_.offsets[i - 1];
    const std::size_t corners = std::size_t(gather_.offsets.back());
    gather_.slots.resize(corners);
    std::vector<Index> slot_element(ranks_.distributed() ? corners : 0);
    std::vector<Index> next(gather_.offsets.begin(), gather_.offsets.end() - 1);
    for_each_corner([&](Index node, std::int64_t slot, Index element) {
      const std::size_t s = std::size_t(next[std::size_t(node)]++);
      gather_.slots[s] = slot;
      if (!slot_element.empty()) slot_element[s] = element;
    });
    if (ranks_.distributed()) ranks_.template plan<Dim>(gather_, slot_element, mesh.n_nodes(), mesh.alive_flags());
  }

  /// Adds the alive elements' lumped masses (and the weighed part, and the element count) to
  /// the nodes, at the configuration `nodes.x`.
  void add_masses(const Mesh<Dim>& mesh, NodeSet<Dim>& nodes) const {
    for_each_block(mesh, [&](const auto& b, const auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      for (Index e = 0; e < b.size(); ++e) {
        if (!mesh.alive(ElementId(b.first + e))) continue;
        const Index* n = b.nodes(e);
        const auto me = fem::lumped_mass<S, Dim>(gather<S>(nodes.x, n), material_of(bs, e).density(), settings_.thickness);
        const bool weighs = !weightless(ElementId(b.first + e));
        for (int a = 0; a < S::n_nodes; ++a) {
          nodes.mass[std::size_t(n[a])] += me[a];
          if (weighs) nodes.weight_mass[std::size_t(n[a])] += me[a];
          ++nodes.n_elements[std::size_t(n[a])];
        }
      }
    });
  }

  /// Every Gauss point of the group's elements at this stress (σ_zz = 0 in plane stress).
  void set_stress(const Mesh<Dim>& mesh, const Group& group, const Voigt<Dim>& s0) {
    for (ElementId e : group.elements)
      for_each_block_mut(mesh, [&](const auto& b, auto& bs) {
        using S = typename std::decay_t<decltype(b)>::Shape;
        if (e.value < b.first || e.value >= b.first + b.size()) return;
        for (int p = 0; p < S::n_points; ++p) {
          Eigen::Map<Voigt<Dim>> s(bs.stress.data() + (std::size_t(e.value - b.first) * S::n_points + std::size_t(p)) * voigt_size<Dim>);
          s = s0;
          if (Dim == 2 && settings_.plane == Plane::stress) s[2] = 0;
        }
      });
  }

  // ------------------------------------------------------------------ element pass --------
  /// Stresses to the next step, their nodal forces into nodes.f_int (added, in ascending element
  /// id whatever the threads), the energies when asked. On ranks, `node_values` (this rank's
  /// sums of its node update) travel with the forces and come back summed over the ranks in
  /// rank order.
  template <bool Energy>
  fem::ElementPassResult element_pass(const Mesh<Dim>& mesh, NodeSet<Dim>& n, Real dt,
                                      std::span<Real> node_values = {}) {
    fem::ElementPassResult total;
    const NodeView nodes = n.view();
    std::size_t offset = 0;
    const bool buffered = this->buffered();
    // one thread on ranks: the kernels add to the nodes as on one process (this rank's own nodes
    // are then complete) and fill the buffer for the nodes it shares
    const bool direct = !buffered || settings_.threads == 1;
    const std::uint8_t* computed = computed_here(mesh);
    const auto started = ranks_.distributed() ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
    for_each_block_mut(mesh, [&](const auto& b, auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      if (b.size() > 0) {
        // (one thread on ranks: only the slots of elements at shared nodes are read)
        const fem::ElementForces buf(buffered ? element_forces_.data() + offset : nullptr, direct,
                                     buffered && direct ? ranks_.buffered() + b.first : nullptr);
        auto run = [&]<fem::PlaneMode P>() {
          return fem::element_pass<S, Dim, P, Energy>(b.first, b.size(), b.connectivity.data(), computed,
                                                      bs, materials_.data(), nodes, dt, settings_.thickness,
                                                      settings_.threads, buf);
        };
        fem::ElementPassResult r;
        if constexpr (Dim == 3) r = run.template operator()<fem::PlaneMode::solid>();
        else if (settings_.plane == Plane::strain) r = run.template operator()<fem::PlaneMode::plane_strain>();
        else r = run.template operator()<fem::PlaneMode::plane_stress>();
        total.add(r);
      }
      offset += std::size_t(b.size()) * S::n_nodes * Dim;
    });
    if (ranks_.distributed()) {
      ranks_.add_kernel_seconds(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
      std::array<Real, fem::ElementRanks::n_node_values> mine{};
      for (std::size_t k = 0; k < node_values.size() && k < mine.size(); ++k) mine[k] = node_values[k];
      ranks_.template complete_forces<Dim>(gather_, element_forces_.data(), n.f_int.data(), n.x.data(), n.v.data(),
                                           settings_.threads, direct,
                                           {Real(total.inverted), Real(total.reached_limit.size()), ranks_.kernel_seconds()},
                                           mine);
      const std::vector<Real>& v = ranks_.pass_values();
      constexpr std::size_t n_values = fem::ElementRanks::n_values;
      std::fill(node_values.begin(), node_values.end(), 0);
      for (std::size_t q = 0; q * n_values < v.size(); ++q)
        for (std::size_t k = 0; k < node_values.size(); ++k) node_values[k] += v[q * n_values + fem::ElementRanks::n_pass_values + k];
      return over_ranks(total);
    }
    if (buffered) fem::gather_forces<Dim>(gather_, element_forces_.data(), n.f_int.data(), mesh.n_nodes(), settings_.threads);
    return total;
  }

  /// The pass's results of every rank together (their values came with the forces): the first
  /// inverted element, the elements that reached their limit in ascending id (gathered only in
  /// a step where some did); the energies stay this rank's (ElementPassResult).
  [[nodiscard]] fem::ElementPassResult over_ranks(const fem::ElementPassResult& mine) const {
    const std::vector<Real>& v = ranks_.pass_values();
    constexpr std::size_t n = fem::ElementRanks::n_values;
    fem::ElementPassResult all;
    all.strain_energy = mine.strain_energy, all.shadow = mine.shadow, all.plastic_work = mine.plastic_work;
    all.hourglass_energy = mine.hourglass_energy, all.hourglass_shadow = mine.hourglass_shadow;
    Real reached = 0;
    for (std::size_t q = 0; q * n < v.size(); ++q) {
      const Real* r = v.data() + q * n;
      const Index inverted = Index(r[0]);
      if (inverted >= 0 && (all.inverted < 0 || inverted < all.inverted)) all.inverted = inverted;
      reached += r[1];
    }
    if (reached > 0) {
      all.reached_limit = parallel::all_gather<Index>(ranks_.communicator(), mine.reached_limit);
      std::sort(all.reached_limit.begin(), all.reached_limit.end());
    }
    return all;
  }

  /// Brings the stresses and states of the listed elements (ascending, or any order every rank
  /// shares) from their owners to every rank; nothing on one rank.
  void share_states(const Mesh<Dim>& mesh, std::span<const Index> elements) {
    if (!ranks_.distributed()) return;
    std::vector<std::byte> mine;
    auto each_field = [&](Index id, auto&& f) {
      with_element_mut(mesh, ElementId(id), [&](const auto& b, auto& bs, Index local) {
        using S = typename std::decay_t<decltype(b)>::Shape;
        f(bs.stress.data() + std::size_t(local) * S::n_points * voigt_size<Dim>, std::size_t(S::n_points * voigt_size<Dim>));
        if constexpr (std::decay_t<decltype(bs)>::stores_state)
          f(bs.state.data() + std::size_t(local) * S::n_points, std::size_t(S::n_points));
        if constexpr (std::decay_t<decltype(bs)>::has_hourglass)
          f(bs.hourglass.data() + std::size_t(local) * fem::hex8r::n_hourglass, std::size_t(fem::hex8r::n_hourglass));
      });
    };
    for (Index id : elements)
      if (ranks_.owns(id))
        each_field(id, [&](const auto* p, std::size_t n) {
          const auto* bytes = reinterpret_cast<const std::byte*>(p);
          mine.insert(mine.end(), bytes, bytes + n * sizeof(*p));
        });
    std::vector<std::byte> all;
    std::vector<std::size_t> counts;
    ranks_.communicator().all_gather(mine, all, counts);
    std::vector<std::size_t> at(counts.size(), 0);
    for (std::size_t q = 1; q < counts.size(); ++q) at[q] = at[q - 1] + counts[q - 1];
    for (Index id : elements) {
      const std::size_t q = std::size_t(ranks_.owner(id));
      each_field(id, [&](auto* p, std::size_t n) {
        if (int(q) != ranks_.rank()) std::memcpy(static_cast<void*>(p), all.data() + at[q], n * sizeof(*p));
        at[q] += n * sizeof(*p);
      });
    }
  }
  /// Per element a digest of its material state at its integration points (0 for a material
  /// without state): what changed between two digests is an element whose material yielded or
  /// damaged between them. The same on every rank where the states are whole.
  [[nodiscard]] std::vector<std::uint64_t> state_digests(const Mesh<Dim>& mesh) const {
    std::vector<std::uint64_t> digest(std::size_t(mesh.n_elements()), 0);
    for_each_block(mesh, [&](const auto& b, const auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      if constexpr (std::decay_t<decltype(bs)>::stores_state) {
        constexpr std::size_t bytes = S::n_points * sizeof(bs.state[0]);
        for (Index e = 0; e < b.size(); ++e) {
          const auto* p = reinterpret_cast<const unsigned char*>(bs.state.data() + std::size_t(e) * S::n_points);
          std::uint64_t h = 1469598103934665603ull;  // FNV-1a
          for (std::size_t k = 0; k < bytes; ++k) h = (h ^ p[k]) * 1099511628211ull;
          digest[std::size_t(b.first + e)] = h;
        }
      }
    });
    return digest;
  }
  /// Per element whether a point of it takes its material's costly path at its present stress
  /// (Material::takes_return: a point on or near a surface, which costs its kernel several times
  /// an elastic one even while it stays elastic); all 0 for a material without the question.
  /// The same on every rank where the states are whole.
  [[nodiscard]] std::vector<std::uint8_t> costly_elements(const Mesh<Dim>& mesh) const {
    std::vector<std::uint8_t> costly(std::size_t(mesh.n_elements()), 0);
    constexpr int N = voigt_size<Dim>;
    if constexpr (requires(const Material& m, const VoigtN<N>& s, const typename Material::State& st) {
                    { m.takes_return(s, st) } -> std::convertible_to<bool>;
                  })
      for_each_block(mesh, [&](const auto& b, const auto& bs) {
        using S = typename std::decay_t<decltype(b)>::Shape;
        for (Index e = 0; e < b.size(); ++e) {
          const Material& m = material_of(bs, e);
          for (std::size_t p = std::size_t(e) * S::n_points; p < std::size_t(e + 1) * S::n_points; ++p) {
            const VoigtN<N> stress = Eigen::Map<const VoigtN<N>>(bs.stress.data() + p * N);
            if (m.takes_return(stress, point_state(bs, p))) {
              costly[std::size_t(b.first + e)] = 1;
              break;
            }
          }
        }
      });
    return costly;
  }
  void restart_kernel_seconds() { ranks_.restart_kernel_seconds(); }
  /// share_states() of every alive element.
  void share_all_states(const Mesh<Dim>& mesh) {
    if (!ranks_.distributed()) return;
    std::vector<Index> alive;
    for (Index e = 0; e < mesh.n_elements(); ++e)
      if (mesh.alive(ElementId(e))) alive.push_back(e);
    share_states(mesh, alive);
  }

  /// The internal forces of one element from its stored stresses (and hourglass resultants) on
  /// the configuration xe, no update.
  template <class S, class BS>
  [[nodiscard]] Corners<S> element_force(const BS& bs, Index local, const Corners<S>& xe) const {
    const Real* stress = bs.stress.data() + std::size_t(local) * S::n_points * voigt_size<Dim>;
    if constexpr (BS::has_hourglass)
      return fem::hex8r::element_force(xe, stress, bs.hourglass.data() + std::size_t(local) * fem::hex8r::n_hourglass);
    else
      return fem::element_force<S, Dim>(xe, stress, settings_.thickness);
  }

  // ----------------------------------------------------------------------- energy --------
  /// Σ w(σ) dV of one element's stored stresses on the configuration xe.
  template <class S, class BS>
  [[nodiscard]] Real element_strain_energy(const BS& bs, Index local, const Corners<S>& xe) const {
    const Material& m = material_of(bs, local);
    Real energy = 0;
    for (int g = 0; g < S::n_points; ++g) {
      const std::size_t p = std::size_t(local) * S::n_points + std::size_t(g);
      const Real dV = point_volume<S, Dim>(xe, g, settings_.thickness);
      const Voigt<Dim> s = Eigen::Map<const Voigt<Dim>>(bs.stress.data() + p * voigt_size<Dim>);
      energy += static_cast<Real>(m.strain_energy_density(s, point_state(bs, p))) * dV;
    }
    return energy;
  }
  /// Σ w(σ) dV of the current stresses on the configuration x (every rank's elements: a
  /// collective on ranks), summed exactly and rounded once.
  [[nodiscard]] Real strain_energy(const Mesh<Dim>& mesh, const std::vector<Real>& x) const {
    return parallel::exact_over_ranks<1>(ranks_.communicator(), {strain_energy_here(mesh, x)})[0];
  }
  /// The strain energy of this rank's elements (all on one process), exact until read.
  [[nodiscard]] ExactSum strain_energy_here(const Mesh<Dim>& mesh, const std::vector<Real>& x) const {
    const std::uint8_t* computed = computed_here(mesh);
    ExactSum total;
    for_each_block(mesh, [&](const auto& b, const auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      const auto parts = parallel::map_coarse_chunks<ExactSum>(b.size(), settings_.threads, [&](Index lo, Index hi) {
        ExactSum part;
        for (Index e = lo; e < hi; ++e)
          if (computed[b.first + e]) part += element_strain_energy<S>(bs, e, gather<S>(x, b.nodes(e)));
        return part;
      });
      for (const ExactSum& part : parts) total += part;
    });
    return total;
  }
  /// Σ |Q|² / 2κ of one element's hourglass resultants (0 for shapes without hourglass modes).
  template <class BS>
  [[nodiscard]] static Real element_hourglass_energy(const BS& bs, Index local) {
    if constexpr (BS::has_hourglass)
      return fem::hex8r::hourglass_energy(bs.hourglass.data() + std::size_t(local) * fem::hex8r::n_hourglass,
                                          bs.hourglass_stiffness[std::size_t(local)]);
    else
      return 0;
  }
  /// κ of one element (0 for shapes without hourglass modes).
  template <class BS>
  [[nodiscard]] static Real hourglass_stiffness(const BS& bs, Index local) {
    if constexpr (BS::has_hourglass) return bs.hourglass_stiffness[std::size_t(local)];
    else return 0;
  }
  /// The energy the hourglass stiffness of the alive one-point hexahedra holds (every rank's
  /// elements: a collective on ranks), summed exactly and rounded once.
  [[nodiscard]] Real hourglass_energy(const Mesh<Dim>& mesh) const {
    return parallel::exact_over_ranks<1>(ranks_.communicator(), {hourglass_energy_here(mesh)})[0];
  }
  /// The hourglass energy of this rank's elements (all on one process), exact until read.
  [[nodiscard]] ExactSum hourglass_energy_here(const Mesh<Dim>& mesh) const {
    const std::uint8_t* computed = computed_here(mesh);
    ExactSum total;
    for_each_block(mesh, [&](const auto& b, const auto& bs) {
      if constexpr (std::decay_t<decltype(bs)>::has_hourglass)
        for (Index e = 0; e < b.size(); ++e)
          if (computed[b.first + e]) total += element_hourglass_energy(bs, e);
    });
    return total;
  }
  /// Below this an energy is round-off: 1e-14 × the largest Young's modulus × the volume.
  [[nodiscard]] Real energy_floor(const Mesh<Dim>& mesh) const {
    Real emax = 0, volume = 0;
    for (const auto& m : materials_) emax = std::max(emax, m.elastic_moduli().young());
    for_each_block(mesh, [&](const auto& b, const auto&) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      for (Index e = 0; e < b.size(); ++e)
        volume += element_volume<S, Dim>(gather<S>(mesh.reference_positions(), b.nodes(e)), settings_.thickness);
    });
    return 1e-14 * emax * volume;
  }

  // ---------------------------------------------------------------------- queries --------
  /// Stress at one Gauss point of an element.
  [[nodiscard]] Voigt<Dim> stress(const Mesh<Dim>& mesh, ElementId e, int point) const {
    Voigt<Dim> s = Voigt<Dim>::Zero();
    with_element(mesh, e, [&](const auto& b, const auto& bs, Index local) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      s = Eigen::Map<const Voigt<Dim>>(bs.stress.data() + (std::size_t(local) * S::n_points + std::size_t(point)) * voigt_size<Dim>);
    });
    return s;
  }
  /// Stress averaged over the element's Gauss points.
  [[nodiscard]] Voigt<Dim> element_stress(const Mesh<Dim>& mesh, ElementId e) const {
    Voigt<Dim> s = Voigt<Dim>::Zero();
    with_element(mesh, e, [&](const auto& b, const auto& bs, Index local) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      for (int g = 0; g < S::n_points; ++g)
        s += Eigen::Map<const Voigt<Dim>>(bs.stress.data() + (std::size_t(local) * S::n_points + std::size_t(g)) * voigt_size<Dim>);
      s /= S::n_points;
    });
    return s;
  }
  /// A material-state field averaged over the element's Gauss points (0 for a stateless material).
  [[nodiscard]] Real state_field(const Mesh<Dim>& mesh, ElementId e, int field) const {
    Real v = 0;
    with_element(mesh, e, [&](const auto& b, const auto& bs, Index local) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      if constexpr (std::decay_t<decltype(bs)>::stores_state) {
        const Material& m = material_of(bs, local);
        for (int g = 0; g < S::n_points; ++g)
          v += static_cast<Real>(m.state_field(bs.state[std::size_t(local) * S::n_points + std::size_t(g)], field));
        v /= S::n_points;
      }
    });
    return v;
  }
  /// The index of a state field by name (Material::state_field_names), or -1.
  [[nodiscard]] static constexpr int state_field_index(std::string_view name) {
    for (std::size_t i = 0; i < Material::state_field_names.size(); ++i)
      if (Material::state_field_names[i] == name) return int(i);
    return -1;
  }
  /// Whether a Gauss point of the element reached its material limit.
  [[nodiscard]] bool reached_limit(const Mesh<Dim>& mesh, ElementId e) const {
    bool any = false;
    with_element(mesh, e, [&](const auto& b, const auto& bs, Index local) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      if constexpr (std::decay_t<decltype(bs)>::stores_state) {
        const Material& m = material_of(bs, local);
        for (int g = 0; g < S::n_points; ++g)
          any = any || m.reached_limit(bs.state[std::size_t(local) * S::n_points + std::size_t(g)]);
      }
    });
    return any;
  }

  /// The stresses, states and the threaded pass's force buffer and gather (what a run changes).
  template <class Archive>
  void serialize(Archive& ar) {
    ar(blocks_, element_forces_, gather_);
  }

 private:
  template <class Self, class F, std::size_t... I>
  static void each_block(Self& self, const Mesh<Dim>& mesh, F& f, std::index_sequence<I...>) {
    using Shapes = typename Mesh<Dim>::Shapes;
    (f(mesh.template block<std::tuple_element_t<I, Shapes>>(), std::get<I>(self.blocks_)), ...);
  }
  /// The material state of point p of a block (a shared empty one when Material stores none).
  template <class BS>
  static const typename Material::State& point_state(const BS& bs, std::size_t p) {
    static const typename Material::State none{};
    if constexpr (BS::stores_state) return bs.state[p];
    else return none;
  }

  SolidSettings settings_;
  std::vector<Material> materials_;
  std::vector<std::uint16_t> element_material_;
  std::vector<std::uint8_t> weightless_;  ///< per element: gravity does not act on it
  Blocks blocks_;
  std::vector<Real> element_forces_;  ///< per element slot, for the threaded pass
  fem::ForceGather gather_;
  fem::ElementRanks ranks_;
};

}  // namespace femdem
