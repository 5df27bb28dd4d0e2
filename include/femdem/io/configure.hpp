#pragma once
/// \file io/configure.hpp
/// A scene file applied to a Simulator the caller owns, so that a custom driver can load a scene
/// (read_scene) and still own the loop: the mesh (meshed by gmsh from a .geo, cut along its
/// cracks), the options, the materials, and configure() for the rest — conditions, initial
/// stresses, particles, the contact law, walls, damping, the time step and the checks. `femdem
/// run` makes the same calls, then runs its loop and writes its outputs.
///
///     const io::Scene sc = io::read_scene("scene.toml");
///     using Law = contact::LinearSpringMohrCoulomb<2>;
///     Simulator<2, MohrCoulombSoftening, Law, InscribedParticle> sim(io::scene_mesh<2>(sc, work_dir),
///                                                                      io::simulator_options<2>(sc));
///     io::configure(sim, sc, io::scene_materials<MohrCoulombSoftening>(sc));
///     sim.prepare();
///     while (sim.time() < *sc.end_time) sim.step();   // the caller's loop
///
/// A Simulator whose contact law is not the scene's linear spring (HertzMindlin, a custom one)
/// gets the particles, walls and contact options from the scene; the caller gives it its law
/// with set_contact_law() before prepare(). Errors name the scene's file and line.
#include "femdem/contact/laws/linear_spring_mohr_coulomb.hpp"
#include "femdem/conversion/rules.hpp"
#include "femdem/dem/generators.hpp"
#include "femdem/io/particles_csv.hpp"
#include "femdem/io/scene.hpp"
#include "femdem/material/linear_elastic.hpp"
#include "femdem/material/mohr_coulomb_softening.hpp"
#include "femdem/mesh/mesh.hpp"
#include "femdem/simulator_options.hpp"
#include "femdem/simulator_slots.hpp"
#include "femdem/time/damping.hpp"

#include <filesystem>
#include <numbers>
#include <string>
#include <type_traits>
#include <vector>

namespace femdem {
template <int Dim, class M, class ContactLaw, class ConversionRule, class DampingPolicy>
class Simulator;
}

namespace femdem::io {

/// Runs f, re-throwing an InputError it raises with the scene's file:line and the entry named.
template <class F>
void in_scene(const Scene& sc, int line, const std::string& entry, F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    throw InputError(line > 0 ? sc.file.string() + ":" + std::to_string(line) : sc.file.string(),
                     entry + ": " + (e.where().empty() ? e.problem() : e.where() + ": " + e.problem()), e.fix());
  }
}

/// The first Dim of a scene's three coordinates.
template <int Dim>
[[nodiscard]] Vec<Dim> vec_of(const std::array<Real, 3>& a) {
  Vec<Dim> v;
  for (int k = 0; k < Dim; ++k) v[k] = a[std::size_t(k)];
  return v;
}

/// Whether the block's faces touch each other: [contact] face_contact, by default on when the
/// body can meet itself (a [[crack]], or a conversion rule that opens voids).
[[nodiscard]] bool face_contact_wanted(const Scene& sc);
/// [contact] steps_per_collision, or its default: a quasi-static scene whose particles local
/// damping slows (restitution is not what it measures) bounds the step for stability only; any
/// other resolves each collision with the law's default steps (a negative value).
[[nodiscard]] Real steps_per_collision(const Scene& sc);

/// The scene's [mesh] (a .msh read; a .geo meshed by gmsh into work_dir first), cut along its
/// [[crack]]s; an empty mesh for a scene of particles only.
template <int Dim>
[[nodiscard]] Mesh<Dim> scene_mesh(const Scene& sc, const std::filesystem::path& work_dir);
extern template Mesh<2> scene_mesh<2>(const Scene&, const std::filesystem::path&);
extern template Mesh<3> scene_mesh<3>(const Scene&, const std::filesystem::path&);

/// The [[material]] tables as models of M, in the scene's order: LinearElastic (every table
/// linear-elastic), or MohrCoulombSoftening (a linear-elastic table becomes a never-yielding one).
template <class M>
[[nodiscard]] std::vector<M> scene_materials(const Scene& sc);
template <>
[[nodiscard]] std::vector<LinearElastic> scene_materials<LinearElastic>(const Scene& sc);
template <>
[[nodiscard]] std::vector<MohrCoulombSoftening> scene_materials<MohrCoulombSoftening>(const Scene& sc);

/// The Simulator options of the scene: plane, thickness, gravity; threads (0: all cores).
template <int Dim>
[[nodiscard]] SimulatorOptions<Dim> simulator_options(const Scene& sc, int threads = 0) {
  SimulatorOptions<Dim> opt;
  opt.plane = sc.plane;
  opt.thickness = Dim == 2 ? sc.thickness : 1.0;
  opt.gravity = vec_of<Dim>(sc.gravity);
  opt.threads = threads;
  opt.hourglass = sc.hourglass;
  opt.balance_interval = Index(sc.balance_interval);
  opt.balance_tolerance = sc.balance_tolerance;
  return opt;
}

/// The scene's particles, its contact options and walls, and (with_law: the Simulator's law is
/// the linear spring) its [contact] law; a Simulator with a contact slot.
template <int Dim, class Sim>
void configure_contacts(Sim& sim, const Scene& sc, bool with_law) {
  for (const auto& p : sc.particles)
    in_scene(sc, p.line, "[[particles]]", [&] {
      if (p.generated) {
        PackingSpec spec;
        spec.count = Index(p.count);
        spec.min_radius = p.radius_min;
        spec.max_radius = p.radius_max;
        spec.density = p.density;
        spec.seed = std::uint64_t(p.seed);
        const auto set = random_packing<Dim>(vec_of<Dim>(p.box_min), vec_of<Dim>(p.box_max), spec, sim.thickness());
        for (Index i = 0; i < set.size(); ++i)
          sim.particles().add(set.position(ParticleId(i)), set.radius()[std::size_t(i)], p.density);
      } else {
        for (const auto& r : read_particles_csv<Dim>(p.file)) sim.particles().add(r.position, r.radius, p.density, r.velocity);
      }
    });
  if (sc.contact) {
    const SceneContact& c = *sc.contact;
    in_scene(sc, c.line, "[contact]", [&] {
      if (with_law) {
        const contact::LinearSpringParameters& prm = c.law;
        if constexpr (requires { sim.set_contact_law(contact::LinearSpringMohrCoulomb<Dim>(prm), c.skin); })
          sim.set_contact_law(contact::LinearSpringMohrCoulomb<Dim>(prm), c.skin);
      }
      sim.set_steps_per_collision(steps_per_collision(sc));
      sim.set_face_contact(face_contact_wanted(sc));
    });
  }
  for (const auto& w : sc.walls)
    in_scene(sc, w.line, "[[wall]]", [&] { sim.add_wall(vec_of<Dim>(w.point), vec_of<Dim>(w.normal)); });
  sim.damp_particles(sc.damp_particles);
}

/// Applies the scene to sim (made from scene_mesh() and simulator_options(); not yet prepared):
/// its materials (from scene_materials(), one per [[material]]), weightless groups, [[boundary]]
/// conditions, [[initial_stress]], the particles, [contact] and [[wall]]s, damping, the release
/// time, the time step and the [checks].
template <int Dim, class M, class ContactLaw, class ConversionRule, class DampingPolicy>
void configure(Simulator<Dim, M, ContactLaw, ConversionRule, DampingPolicy>& sim, const Scene& sc,
               const std::vector<M>& materials) {
  if (materials.size() != sc.materials.size())
    throw InputError(sc.file.string(),
                     "io::configure: " + std::to_string(materials.size()) + " materials for " +
                         std::to_string(sc.materials.size()) + " [[material]] tables",
                     "pass io::scene_materials<M>(scene)");
  if constexpr (has_contact_law<ContactLaw>)
    configure_contacts<Dim>(sim, sc, std::is_same_v<ContactLaw, contact::LinearSpringMohrCoulomb<Dim>>);
  if constexpr (!std::is_same_v<M, NoMaterial>)  // (a particles-only Simulator: the scene has no materials)
    for (std::size_t i = 0; i < sc.materials.size(); ++i)
      in_scene(sc, sc.materials[i].line, "[[material]]", [&] {
        sim.set_material(sc.materials[i].group, materials[i]);
        if (!sc.materials[i].gravity) sim.set_weightless(sc.materials[i].group);
      });
  for (const auto& b : sc.boundaries)
    in_scene(sc, b.line, "[[boundary]]", [&] {
      (void)sim.mesh().group(b.group);
      for (int ax : b.fix) sim.fix(b.group, Axis(ax));
      for (int k = 0; k < Dim; ++k)
        if (b.velocity[std::size_t(k)]) sim.prescribe_velocity(b.group, Axis(k), *b.velocity[std::size_t(k)], b.ramp_time);
      if (b.traction) sim.apply_traction(b.group, vec_of<Dim>(*b.traction), b.ramp_time);
      if (b.pressure) sim.apply_pressure(b.group, *b.pressure, b.ramp_time);
    });
  for (const auto& is : sc.initial_stresses)
    in_scene(sc, is.line, "[[initial_stress]]", [&] {
      Voigt<Dim> s;
      for (int k = 0; k < voigt_size<Dim>; ++k) s[k] = is.stress[std::size_t(k)];
      sim.set_initial_stress(is.group, s);
    });
  if constexpr (std::is_same_v<DampingPolicy, ShippedDamping>) {
    if (sc.damping == "local") sim.set_damping(LocalDamping{sc.damping_alpha});
    else if (sc.damping == "viscous")
      sim.set_damping(ViscousDamping{2 * sc.damping_ratio * 2 * std::numbers::pi * sc.damping_frequency});
  }
  if constexpr (ConversionRule::removes_elements) sim.set_release_time(sc.release_time);
  if (sc.dt) sim.set_time_step(*sc.dt);
  else sim.use_automatic_time_step(sc.safety);
  NumericalChecks checks;
  checks.energy_tolerance = sc.energy_tolerance;
  checks.energy_interval = Index(sc.energy_interval);
  checks.time_step_interval = Index(sc.time_step_interval);
  checks.enforce_stable_step = sc.enforce_stable_step;
  sim.set_checks(checks);
}

}  // namespace femdem::io
