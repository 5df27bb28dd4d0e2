// Tutorial: a coupled FEM/DEM driver of your own, step by step.
//
// The seed's rock uniaxial compression, written as a C++ program instead of a scene file: a
// plane-strain sample of strain-softening Mohr–Coulomb rock is squeezed between two platens;
// elements whose plastic strain reaches the limit become particles (the seed's inscribed
// particle), which then touch each other and the remaining elements through the linear spring
// contact law. The program owns the loop, records the platen stress, and checks the peak against
// the closed form UCS = 2 C cos φ / (1 − sin φ) and the run against the energy balance.
// README.md walks through it; every step below is one idea.
#include <femdem/femdem.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace femdem;

int main() {
  // ---- 1. The mesh: 50 mm × 100 mm, 12 × 24 cells of two triangles each. The generator names
  // the groups: "body" (the elements), "bottom", "top", "left", "right" and the corners.
  const Real width = 0.05, height = 0.1;
  Mesh<2> mesh = structured_rectangle({width, height}, 12, 24, CellShape::triangle);

  // ---- 2. The policies, chosen at compile time. The material kernel, the contact law and the
  // conversion rule are template parameters: the step dispatches statically, and this
  // combination is one the library ships compiled (shipped_simulators.hpp), so the program
  // builds in seconds. Another policy of your own compiles here instead.
  using Law = contact::LinearSpringMohrCoulomb<2>;
  using Sim = Simulator<2, MohrCoulombSoftening, Law, InscribedParticle>;
  Sim sim(std::move(mesh), {.plane = Plane::strain, .thickness = 1.0});

  // ---- 3. The rock (the seed's Table 1): E, ν, C, T, φ, ψ and the plastic strains at which
  // cohesion and tension are gone — the conversion trigger.
  MohrCoulombSoftening::Parameters rock;
  rock.density = 2700;
  rock.young_modulus = 30e9;
  rock.poisson_ratio = 0.25;
  rock.cohesion = 3e6;
  rock.tensile_strength = 1e6;
  rock.friction_angle = 40;
  rock.dilation_angle = 10;
  rock.shear_strain_limit = 0.01;
  rock.tensile_strain_limit = 0.001;
  sim.set_material("body", MohrCoulombSoftening(rock));

  // ---- 4. Contacts: the particles of failed elements with each other, with the blocks, and the
  // blocks' faces with each other (the voids that conversion leaves close). Stiffness per contact
  // area of the order of E / h.
  Law::Parameters spring;
  spring.normal_stiffness = 1e13;
  spring.shear_stiffness = 4e12;
  spring.friction_angle = 40;
  sim.set_contact_law(Law(spring));
  sim.set_face_contact(true);  // (the default where conversion opens voids; said for the reader)

  // ---- 5. Loading: frictionless platens (normal motion only) moving at 2.5 mm/s each, ramped
  // in over 0.2 ms; one corner held sideways so that the sample cannot drift. Local damping
  // (FLAC's) makes the explicit dynamics quasi-static; the step is 0.9 × the provable bound.
  sim.prescribe_velocity("top", Axis::y, -2.5e-3, 2e-4);
  sim.prescribe_velocity("bottom", Axis::y, 2.5e-3, 2e-4);
  sim.fix("corner_ll", Axis::x);
  sim.set_damping(LocalDamping{0.8});
  sim.use_automatic_time_step(0.9);

  // ---- 6. The loop is yours: step, read what you need, decide when to stop. The platen stress
  // is the sum of the top nodes' reactions over the sample's width.
  const Group& top = sim.mesh().group("top");
  auto platen_stress = [&] {
    Real f = 0;
    for (NodeId n : top.nodes) f += sim.reaction(n)[1];
    return -f / (width * sim.thickness());
  };
  const Real strain_rate = 2 * 2.5e-3 / height;
  const Real end_strain = 1.6e-3;  // four times the peak strain (about 4e-4 for this rock): the softening
  Real peak = 0, strain_at_peak = 0;
  Index most_contacts = 0;
  while (sim.time() * strain_rate < end_strain) {
    sim.step();
    if (sim.step_count() % 100 == 0) {  // (a reaction is cheap, but a hundred steps are 0.03 % strain)
      const Real s = platen_stress();
      if (s > peak) peak = s, strain_at_peak = sim.time() * strain_rate;
      most_contacts = std::max(most_contacts, sim.n_contacts());
    }
  }
  sim.request_energy();  // the ledger of the last step, for the balance below
  sim.step();

  // ---- 7. Check the result against the closed form and the energy balance.
  const Real phi = rock.friction_angle * std::numbers::pi / 180;
  const Real ucs = 2 * rock.cohesion * std::cos(phi) / (1 - std::sin(phi));
  const EnergyLedger e = sim.energy();
  const Real error = (peak - ucs) / ucs;
  fmt::print("tutorial: peak {:.3f} MPa at strain {:.3e} (plane-strain UCS {:.3f} MPa, {:+.1f} %); {} elements "
             "converted into {} particles, up to {} contacts; energy balance error {:.1e}; {} steps\n",
             1e-6 * peak, strain_at_peak, 1e-6 * ucs, 100 * error, sim.n_converted(), sim.n_particles(),
             most_contacts, e.balance_error(), sim.step_count());
  const bool ok = std::abs(error) < 0.1 && sim.n_converted() > 0 && most_contacts > 0 && e.balance_error() < 0.01;
  if (!ok)
    fmt::print("tutorial: FAILED (the peak should lie within 10 % of the UCS, elements convert and touch, the "
               "balance hold)\n");
  return ok ? 0 : 1;
}
