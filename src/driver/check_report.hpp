#pragma once
// What `femdem check` prints, and the initial-overlap note it shares with `run` (the driver's
// own: the library reports InitialOverlap, the words are the command's).
#include "femdem/contact/initial_overlap.hpp"
#include "femdem/fem/solid.hpp"
#include "femdem/io/configure.hpp"
#include "femdem/io/scene.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <ostream>
#include <string>
#include <type_traits>

namespace femdem::cli {

/// Contacts may start overlapping by this share of the smaller radius without
/// [contact] allow_initial_overlap: a generated packing's round-off, not a misplaced particle.
inline constexpr Real initial_overlap_limit = 0.05;

/// The deepest initial overlap in words ("" when nothing overlaps). Throws InputError, at the
/// scene's [contact] line, for an overlap beyond initial_overlap_limit without allow_initial_overlap.
template <int Dim, class Sim>
[[nodiscard]] std::string initial_overlap_note(const io::Scene& sc, const Sim& sim) {
  const InitialOverlap& o = sim.initial_overlap();
  if (o.n_overlaps == 0) return {};
  const auto at = [&](Index i) {
    const Vec<Dim> x = sim.particles().position(ParticleId(i));
    return Dim == 2 ? fmt::format("({:.4g}, {:.4g})", x[0], x[1]) : fmt::format("({:.4g}, {:.4g}, {:.4g})", x[0], x[1], x[Dim - 1]);
  };
  std::string pair = fmt::format("particle {} at {}", o.particle, at(o.particle));
  if (o.with == InitialOverlap::With::particle) pair = fmt::format("particles {} at {} and {} at {}", o.particle, at(o.particle), o.other, at(o.other));
  else if (o.with == InitialOverlap::With::wall) pair += fmt::format(" and wall {}", o.other);
  else pair += " and a face of the block";
  std::string note = fmt::format("{} start{} overlapping, storing {:.4g} J; the deepest: {} by {:.4g} m ({:.3g} % of the {} radius)",
                                 o.n_overlaps == 1 ? std::string("1 contact") : fmt::format("{} contacts", o.n_overlaps),
                                 o.n_overlaps == 1 ? "s" : "", o.total_energy, pair, o.overlap, 100 * o.relative(),
                                 o.with == InitialOverlap::With::particle ? "smaller" : "particle's");
  if (o.relative() > initial_overlap_limit && !sc.contact->allow_initial_overlap)
    throw InputError(fmt::format("{}:{}", sc.file.string(), sc.contact->line),
                     fmt::format("{}, beyond {:.0f} % of the radius: their springs would throw them apart at the first step",
                                 note, 100 * initial_overlap_limit),
                     "place the particles apart (or give smaller radii), or set [contact] allow_initial_overlap = true "
                     "to let the stored energy act");
  return note;
}

/// The report of `femdem check SCENE`: the model, mesh, groups, materials (with the strength
/// factors of a heterogeneous one, read back from the elements), contacts, the step and the run.
template <int Dim, class Conversion, class Sim>
void print_check_report(std::ostream& out, const io::Scene& sc, const Sim& sim, const std::string& overlap_note,
                        double n_steps) {
  using M = typename Sim::Material;
  const Mesh<Dim>& m = sim.mesh();
  const auto stable = sim.stable_time_step();
  const Real dt = sim.time_step();
  std::string shapes;
  m.for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    if (b.size()) shapes += fmt::format("{}{} {}", shapes.empty() ? "" : ", ", b.size(), S::name);
  });
  std::string groups;
  for (const auto& g : m.groups()) groups += (groups.empty() ? "" : ", ") + g.name;
  fmt::print(out, "femdem check: {}\n", sc.file.string());
  fmt::print(out, "  model      {}D{}\n", Dim,
             Dim == 2 ? fmt::format(" plane {}, thickness {} m", sc.plane == Plane::strain ? "strain" : "stress", sc.thickness)
                      : std::string{});
  if (m.n_elements() > 0)
    fmt::print(out, "  mesh       {}: {} nodes, {} elements ({})\n", m.source(), m.n_nodes(), m.n_elements(), shapes);
  if (!sc.cracks.empty())
    fmt::print(out, "  cracks     {} [[crack]]{}: {} element {} cut\n", sc.cracks.size(), sc.cracks.size() == 1 ? "" : "s",
               m.n_crack_faces(), Dim == 2 ? "edges" : "faces");
  if (sim.n_particles() > 0) fmt::print(out, "  particles  {}\n", sim.n_particles());
  fmt::print(out, "  groups     {}\n", groups);
  fmt::print(out, "  materials  {}\n", sc.materials.size());
  if constexpr (Solid<Dim, M>::state_field_index("cohesion") >= 0) {
    constexpr int cohesion_field = Solid<Dim, M>::state_field_index("cohesion");  // (looked up by name)
    for (const auto& mat : sc.materials) {
      const auto& p = mat.parameters;
      if (p.strength_weibull_modulus == 0 || !(p.cohesion > 0) || !m.has_group(mat.group)) continue;
      // read back from the elements' states, so that the line shows what the model holds
      Real lo = infinity, hi = 0, sum = 0;
      const auto& elements = m.group(mat.group).elements;
      for (const ElementId e : elements) {
        const Real w = sim.element_state_field(e, cohesion_field) / p.cohesion;
        lo = std::min(lo, w);
        hi = std::max(hi, w);
        sum += w;
      }
      fmt::print(out, "  strength   {}: Weibull modulus {}, seed {}: factors {:.3f} to {:.3f}, mean {:.4f} over {} elements\n",
                 mat.group, p.strength_weibull_modulus, p.strength_seed, lo, hi, sum / Real(elements.size()), elements.size());
    }
  }
  if (io::face_contact_wanted(sc)) fmt::print(out, "  contact    the block's faces touch each other (face contact)\n");
  if (!overlap_note.empty()) fmt::print(out, "  overlap    {}\n", overlap_note);
  if (std::isfinite(stable.dt)) fmt::print(out, "  stable Δt  {:.6g} s (set by {})\n", stable.dt, sim.stable_step_cause());
  fmt::print(out, "  Δt         {:.6g} s ({})\n", dt, sc.dt ? "fixed" : fmt::format("auto, safety {}", sc.safety));
  if constexpr (Conversion::removes_elements)
    fmt::print(out, "  conversion {}{}\n", sc.conversion_rule,
               sim.release_time() > 0 ? fmt::format(", a converted element's forces fall to zero over {:.6g} s (~{:.0f} steps)",
                                                    sim.release_time(), sim.release_time() / dt)
                                      : std::string(", a converted element's forces vanish at once"));
  fmt::print(out, "  run        {:.0f} steps{}\n", n_steps, sc.end_time ? fmt::format(" to t = {:.6g} s", *sc.end_time) : "");
  fmt::print(out, "OK\n");
}

}  // namespace femdem::cli
