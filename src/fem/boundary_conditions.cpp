#include "femdem/fem/boundary_conditions.hpp"

#include "femdem/mesh/skin.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace femdem {

namespace {
const char* axis_name(int a) { return a == 0 ? "x" : (a == 1 ? "y" : "z"); }

void check_ramp(const std::string& group, Real ramp) {
  if (!(ramp >= 0) || !std::isfinite(ramp))
    throw InputError(fmt::format("boundary condition on group '{}'", group),
                     fmt::format("ramp_time must be zero or positive (got {})", ramp),
                     "give the ramp duration in seconds, or leave it out for none");
}
}  // namespace

template <int Dim>
void BoundaryConditions<Dim>::fix(const std::string& group, Axis axis) {
  specs_.push_back({Kind::fixed, group, int(axis), 0, Vec<Dim>::Zero(), 0, -1});
}

template <int Dim>
void BoundaryConditions<Dim>::prescribe_velocity(const std::string& group, Axis axis, Real v, Real ramp) {
  check_ramp(group, ramp);
  if (!std::isfinite(v))
    throw InputError(fmt::format("velocity on group '{}'", group), "the velocity is not a finite number",
                     "give the velocity in m/s");
  specs_.push_back({Kind::velocity, group, int(axis), v, Vec<Dim>::Zero(), ramp, -1});
}

template <int Dim>
void BoundaryConditions<Dim>::prescribe_velocity(const std::string& group, Axis axis, VelocityFunction v) {
  velocity_functions_.push_back(std::move(v));
  specs_.push_back({Kind::function, group, int(axis), 0, Vec<Dim>::Zero(), 0,
                    int(velocity_functions_.size()) - 1});
}

template <int Dim>
void BoundaryConditions<Dim>::apply_traction(const std::string& group, const Vec<Dim>& t, Real ramp) {
  check_ramp(group, ramp);
  if (!t.allFinite())
    throw InputError(fmt::format("traction on group '{}'", group), "the traction is not finite",
                     "give the traction in Pa");
  specs_.push_back({Kind::traction, group, 0, 0, t, ramp, -1});
}

template <int Dim>
void BoundaryConditions<Dim>::apply_traction(const std::string& group, TractionFunction t) {
  traction_functions_.push_back(std::move(t));
  specs_.push_back({Kind::traction_function, group, 0, 0, Vec<Dim>::Zero(), 0,
                    int(traction_functions_.size()) - 1});
}

template <int Dim>
void BoundaryConditions<Dim>::apply_pressure(const std::string& group, Real p, Real ramp) {
  check_ramp(group, ramp);
  if (!std::isfinite(p))
    throw InputError(fmt::format("pressure on group '{}'", group), "the pressure is not finite",
                     "give the pressure in Pa");
  specs_.push_back({Kind::pressure, group, 0, p, Vec<Dim>::Zero(), ramp, -1});
}

template <int Dim>
void BoundaryConditions<Dim>::resolve(const Mesh<Dim>& mesh) {
  constrained_.clear();
  loaded_.clear();
  slot_.assign(std::size_t(mesh.n_nodes()), -1);
  std::unique_ptr<FaceIndex<Dim>> faces;
  for (int si = 0; si < int(specs_.size()); ++si) {
    const Spec& s = specs_[std::size_t(si)];
    const Group& g = mesh.group(s.group);
    const bool is_load = s.kind == Kind::traction || s.kind == Kind::traction_function || s.kind == Kind::pressure;
    if (!is_load) {
      if (s.axis >= Dim)
        throw InputError(fmt::format("boundary condition on group '{}'", s.group),
                         fmt::format("axis {} does not exist in a {}D model", axis_name(s.axis), Dim),
                         Dim == 2 ? "use \"x\" or \"y\"" : "use \"x\", \"y\" or \"z\"");
      if (g.nodes.empty())
        throw InputError(mesh.source(), fmt::format("group '{}' has no nodes to constrain", s.group),
                         "give the constraint a group of points, edges/faces or elements");
      for (NodeId n : g.nodes) {
        Index& slot = slot_[std::size_t(n.value)];
        if (slot < 0) {
          slot = Index(constrained_.size());
          ConstrainedNode c{n.value, {}, Vec<Dim>::Zero()};
          c.spec.fill(-1);
          constrained_.push_back(c);
        }
        int& owner = constrained_[std::size_t(slot)].spec[std::size_t(s.axis)];
        if (owner >= 0 && owner != si) {
          const Spec& o = specs_[std::size_t(owner)];
          auto zero_velocity = [](const Spec& x) {
            return x.kind == Kind::fixed || (x.kind == Kind::velocity && x.value == 0);
          };
          const bool same = (zero_velocity(o) && zero_velocity(s)) ||
                            (o.kind == Kind::velocity && s.kind == Kind::velocity && o.value == s.value &&
                             o.ramp == s.ramp);
          if (!same)
            throw InputError(mesh.describe(n),
                             fmt::format("its {} velocity is prescribed twice, differently, by the conditions on "
                                         "groups '{}' and '{}'",
                                         axis_name(s.axis), o.group, s.group),
                             "a dof can have one prescription only: make the groups disjoint or the "
                             "prescriptions equal");
          continue;
        }
        owner = si;
      }
      continue;
    }
    if (g.facets.empty())
      throw InputError(mesh.source(),
                       fmt::format("group '{}' carries a {} but has no boundary {}", s.group,
                                   s.kind == Kind::pressure ? "pressure" : "traction", Dim == 2 ? "edges" : "faces"),
                       fmt::format("loads act on a physical {} group of the mesh (the body's boundary)",
                                   Dim == 2 ? "curve" : "surface"));
    if (!faces) faces = std::make_unique<FaceIndex<Dim>>(mesh);
    for (const Facet& f : g.facets) {
      const auto own = faces->owners(f);
      auto names = [&] {
        std::string t;
        for (int a = 0; a < f.size; ++a) t += fmt::format("{}{}", a ? " " : "", mesh.node_tag(NodeId(f.nodes[std::size_t(a)])));
        return t;
      };
      if (own.empty())
        throw InputError(mesh.source(),
                         fmt::format("a facet of group '{}' (node tags {}) is not a face of any element", s.group, names()),
                         "boundary groups must lie on element faces: mesh the boundary curves/surfaces "
                         "together with the body");
      if (own.size() > 1 && s.kind == Kind::pressure)
        throw InputError(mesh.source(),
                         fmt::format("a facet of group '{}' (node tags {}) lies inside the body, where a "
                                     "pressure has no outward normal",
                                     s.group, names()),
                         "apply pressure on the body's boundary only");
      loaded_.push_back({own.front().nodes, si});
    }
  }
}

template <int Dim>
Real BoundaryConditions<Dim>::dof_velocity(const Spec& s, Real t, const Vec<Dim>& X) const {
  switch (s.kind) {
    case Kind::fixed: return 0;
    case Kind::velocity: return s.value * ramp_factor(s, t);
    case Kind::function: return velocity_functions_[std::size_t(s.function)](t, X);
    default: return 0;
  }
}

template <int Dim>
void BoundaryConditions<Dim>::add_surface_loads(Real t, const Real* x, Real thickness, Real* f) const {
  auto P = [&](Index n) { return Vec<Dim>(Eigen::Map<const Vec<Dim>>(x + std::size_t(n) * Dim)); };
  for (const LoadedFacet& lf : loaded_) {
    const Spec& s = specs_[std::size_t(lf.spec)];
    const Real r = ramp_factor(s, t);
    // Gauss rule on the facet: points (shape values N_a) and area vectors dA (outward).
    std::array<std::array<Real, 4>, 4> N{};
    std::array<Vec<Dim>, 4> dA{};
    int np = 0;
    if constexpr (Dim == 2) {
      const Vec<2> a = P(lf.nodes.nodes[0]), b = P(lf.nodes.nodes[1]);
      const Vec<2> area(0.5 * (b[1] - a[1]) * thickness, -0.5 * (b[0] - a[0]) * thickness);  // per unit ξ
      const Real g = 0.57735026918962576451;
      np = 2;
      for (int p = 0; p < 2; ++p) {
        const Real xi = p == 0 ? -g : g;
        N[std::size_t(p)] = {0.5 * (1 - xi), 0.5 * (1 + xi), 0, 0};
        dA[std::size_t(p)] = area;  // weight 1
      }
    } else if (lf.nodes.size == 3) {
      const Vec<3> a = P(lf.nodes.nodes[0]), b = P(lf.nodes.nodes[1]), c = P(lf.nodes.nodes[2]);
      const Vec<3> area = (b - a).cross(c - a) / 6.0;  // weight 1/6 per point
      static constexpr Real pts[3][2] = {{1.0 / 6, 1.0 / 6}, {2.0 / 3, 1.0 / 6}, {1.0 / 6, 2.0 / 3}};
      np = 3;
      for (int p = 0; p < 3; ++p) {
        N[std::size_t(p)] = {1 - pts[p][0] - pts[p][1], pts[p][0], pts[p][1], 0};
        dA[std::size_t(p)] = area;
      }
    } else {
      std::array<Vec<3>, 4> c;
      for (int a = 0; a < 4; ++a) c[std::size_t(a)] = P(lf.nodes.nodes[std::size_t(a)]);
      static constexpr Real ref[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      const Real g = 0.57735026918962576451;
      np = 4;
      for (int p = 0; p < 4; ++p) {
        const Real xi = ref[p][0] * g, eta = ref[p][1] * g;
        Vec<3> dxi = Vec<3>::Zero(), deta = Vec<3>::Zero();
        for (int a = 0; a < 4; ++a) {
          N[std::size_t(p)][std::size_t(a)] = 0.25 * (1 + ref[a][0] * xi) * (1 + ref[a][1] * eta);
          dxi += 0.25 * ref[a][0] * (1 + ref[a][1] * eta) * c[std::size_t(a)];
          deta += 0.25 * ref[a][1] * (1 + ref[a][0] * xi) * c[std::size_t(a)];
        }
        dA[std::size_t(p)] = dxi.cross(deta);
      }
    }
    for (int p = 0; p < np; ++p) {
      Vec<Dim> force;  // force of this Gauss point
      if (s.kind == Kind::pressure) {
        force = -s.value * r * dA[std::size_t(p)];
      } else {
        Vec<Dim> tr = s.vector * r;
        if (s.kind == Kind::traction_function) {
          Vec<Dim> xg = Vec<Dim>::Zero();
          for (int a = 0; a < lf.nodes.size; ++a) xg += N[std::size_t(p)][std::size_t(a)] * P(lf.nodes.nodes[std::size_t(a)]);
          tr = traction_functions_[std::size_t(s.function)](t, xg);
        }
        force = tr * dA[std::size_t(p)].norm();
      }
      for (int a = 0; a < lf.nodes.size; ++a)
        for (int k = 0; k < Dim; ++k)
          f[std::size_t(lf.nodes.nodes[std::size_t(a)]) * Dim + k] += N[std::size_t(p)][std::size_t(a)] * force[k];
    }
  }
}

template <int Dim>
void BoundaryConditions<Dim>::constrain_inverse_mass(Real* inverse_mass) const {
  for (const auto& c : constrained_)
    for (int k = 0; k < Dim; ++k)
      if (c.spec[std::size_t(k)] >= 0) inverse_mass[std::size_t(c.node) * Dim + k] = 0;
}

template <int Dim>
typename BoundaryConditions<Dim>::ConstraintWork BoundaryConditions<Dim>::apply_constraints(
    Real t_half, Real dt_v, const Real* mass, const Real* reference, const Real* f_ext, const Real* f_int,
    Real* velocity, const std::uint8_t* counted, Real* work_external) {
  ConstraintWork w;
  for (auto& c : constrained_) {
    const Vec<Dim> X = Eigen::Map<const Vec<Dim>>(reference + std::size_t(c.node) * Dim);
    const Real m = mass[c.node];
    const bool books = !counted || counted[c.node];
    for (int k = 0; k < Dim; ++k) {
      const int si = c.spec[std::size_t(k)];
      if (si < 0) {
        c.reaction[k] = 0;
        continue;
      }
      const std::size_t d = std::size_t(c.node) * Dim + k;
      const Real v_old = velocity[d];
      const Real v_p = dof_velocity(specs_[std::size_t(si)], t_half, X);
      const Real F = f_ext[d] - f_int[d];
      const Real R = m * (v_p - v_old) / dt_v - F;
      const Real vn = 0.5 * (v_old + v_p);
      if (books) {
        w.reaction_work += dt_v * R * vn;
        w.external_correction += dt_v * f_ext[d] * (vn - v_p);
        if (work_external) work_external[c.node] += dt_v * R * vn + dt_v * f_ext[d] * (vn - v_p);
      }
      velocity[d] = v_p;
      c.reaction[k] = R;
    }
  }
  return w;
}

template <int Dim>
Vec<Dim> BoundaryConditions<Dim>::reaction(NodeId n) const {
  const Index s = slot_.empty() ? -1 : slot_[std::size_t(n.value)];
  return s < 0 ? Vec<Dim>::Zero() : constrained_[std::size_t(s)].reaction;
}

template <int Dim>
void BoundaryConditions<Dim>::reactions_to(Real* per_node) const {
  for (const auto& c : constrained_)
    for (int k = 0; k < Dim; ++k) per_node[std::size_t(c.node) * Dim + k] = c.reaction[k];
}

template <int Dim>
void BoundaryConditions<Dim>::reactions_from(const Real* per_node) {
  for (auto& c : constrained_)
    for (int k = 0; k < Dim; ++k) c.reaction[k] = per_node[std::size_t(c.node) * Dim + k];
}

template <int Dim>
std::vector<Index> BoundaryConditions<Dim>::loaded_nodes() const {
  std::vector<Index> nodes;
  for (const LoadedFacet& lf : loaded_) nodes.insert(nodes.end(), lf.nodes.nodes.begin(), lf.nodes.nodes.begin() + lf.nodes.size);
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

template <int Dim>
bool BoundaryConditions<Dim>::constrained(NodeId n, int axis) const {
  const Index s = slot_.empty() ? -1 : slot_[std::size_t(n.value)];
  return s >= 0 && constrained_[std::size_t(s)].spec[std::size_t(axis)] >= 0;
}

template <int Dim>
Real BoundaryConditions<Dim>::prescribed_velocity(NodeId n, int axis, Real t, const Vec<Dim>& X) const {
  const Index s = slot_[std::size_t(n.value)];
  return dof_velocity(specs_[std::size_t(constrained_[std::size_t(s)].spec[std::size_t(axis)])], t, X);
}

template class BoundaryConditions<2>;
template class BoundaryConditions<3>;

}  // namespace femdem
