// The softening Mohr–Coulomb in a structure: the single-element response against its closed form,
// the seed's uniaxial compression against the analytic UCS, and the known limits of the method
// (mesh-dependent dissipation without a crack band, slivers, loading too fast).
#include "support.hpp"
#include "support_fem.hpp"
#include "support_rock.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <numbers>

using namespace femdem;
using Catch::Matchers::Contains;

namespace {
constexpr Real E = 30e9, nu = 0.25, C0 = 3e6, T0 = 1e6;
const Real E_plane = E / (1 - nu * nu);  // plane strain, lateral stress free: 32 GPa

using test::seed_rock;

/// Axial stress of one material point in plane-strain uniaxial compression (σxx = 0, εzz = 0) at
/// axial strain ε: elastic with E' to the UCS, then softening with slope E'H / (H − E'), where
/// H = 2 √Nφ C0 k / ē^ps is the loss of strength per unit axial plastic strain and
/// k = √((1 + Nψ + Nψ²) / 3) converts the axial plastic strain into e^ps; zero once C is gone.
Real single_point_stress(Real strain) {
  const Real sin_phi = std::sin(40 * std::numbers::pi / 180), sin_psi = std::sin(10 * std::numbers::pi / 180);
  const Real n_phi = (1 + sin_phi) / (1 - sin_phi), n_psi = (1 + sin_psi) / (1 - sin_psi);
  const Real ucs = 2 * C0 * std::sqrt(n_phi), k = std::sqrt((1 + n_psi + n_psi * n_psi) / 3);
  const Real H = 2 * std::sqrt(n_phi) * C0 * k / 0.01;
  const Real peak_strain = ucs / E_plane;
  if (strain <= peak_strain) return E_plane * strain;
  return std::max(Real(0), ucs + E_plane * H / (H - E_plane) * (strain - peak_strain));
}

/// A bar of square Quad4 cells, nx × ny, length 0.1 m, whose middle column is 5 % weaker in tension
/// (where the crack starts). Groups: "body", "weak", "xmin", "xmax", "ymin".
Mesh<2> bar_with_weak_column(Index nx, Index ny) {
  const Real h = 0.1 / Real(nx);
  MeshBuilder<2> b;
  b.set_source("tension bar");
  auto node = [&](Index i, Index j) { return NodeId{j * (nx + 1) + i}; };
  for (Index j = 0; j <= ny; ++j)
    for (Index i = 0; i <= nx; ++i) {
      b.add_node(Vec<2>(Real(i) * h, Real(j) * h));
      if (i == 0) b.add_node_to_group("xmin", node(i, j));
      if (i == nx) b.add_node_to_group("xmax", node(i, j));
      if (j == 0) b.add_node_to_group("ymin", node(i, j));
    }
  for (Index j = 0; j < ny; ++j)
    for (Index i = 0; i < nx; ++i) {
      const ElementId e = b.add_element<Quad4>({node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)});
      b.add_to_group(i == nx / 2 ? "weak" : "body", e);
    }
  return b.build();
}

/// Pulls the bar apart until its crack has fully softened; returns the plastic work (J per m of
/// thickness) and the peak stress carried across the bar (Pa).
std::pair<Real, Real> pull_bar(Index nx, Real tensile_fracture_energy) {
  const Index ny = std::max<Index>(2, nx / 5);
  auto rock = seed_rock();
  rock.tensile_fracture_energy = tensile_fracture_energy;
  auto weak = rock;
  weak.tensile_strength = 0.95 * T0;
  Simulator<2, MohrCoulombSoftening> sim{bar_with_weak_column(nx, ny)};
  sim.set_material("body", MohrCoulombSoftening(rock));
  sim.set_material("weak", MohrCoulombSoftening(weak));
  sim.fix("xmin", Axis::x);
  sim.fix("ymin", Axis::y);
  sim.prescribe_velocity("xmax", Axis::x, 5e-3, 2e-4);
  sim.set_damping(LocalDamping{0.8});
  sim.use_automatic_time_step(0.9);
  sim.prepare();
  const Real height = 0.1 / Real(nx) * Real(ny);
  Real peak = 0;
  // the load that crosses the crack, read at the fixed end (the pulled end adds the force that
  // accelerates the bar, about ρ c v)
  const auto& left = sim.mesh().group("xmin").nodes;
  sim.add_observer(every_steps(20), [&](const SimulatorView<2>& s) {
    Real f = 0;
    for (NodeId n : left) f -= s.reaction(n)[0];
    peak = std::max(peak, f / height);
  });
  // to an opening of 2.5 × the largest full-softening opening 2 G_f / T0 (or ē^pt h)
  const Real opening = 2.5 * std::max(2 * tensile_fracture_energy / T0, 0.001 * 0.1 / Real(nx));
  sim.run_until((opening + 2 * T0 / E_plane * 0.1) / 5e-3);
  sim.request_energy();
  sim.step();
  CHECK(sim.energy().balance_error() < 0.01);
  return {sim.energy().plastic / height, peak};
}

struct Curve {
  std::vector<double> strain, stress;
  double peak = 0, peak_strain = 0, slope = 0;
};

/// The platen stress–strain curve of a uniaxial-compression run (0.1 m × 0.2 m sample).
Curve ucs_curve(const std::filesystem::path& out) {
  auto c = test::read_csv_columns(out / "history.csv");
  Curve r;
  for (std::size_t i = 0; i < c["time"].size(); ++i) {
    r.strain.push_back((c["bottom_uy"][i] - c["top_uy"][i]) / 0.2);
    r.stress.push_back(-c["top_force_y"][i] / 0.1);
  }
  const auto at = std::size_t(std::max_element(r.stress.begin(), r.stress.end()) - r.stress.begin());
  r.peak = r.stress[at];
  r.peak_strain = r.strain[at];
  // least-squares slope over 10–60 % of the peak strain (past the ramp, before any yielding)
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < at; ++i)
    if (r.strain[i] > 0.1 * r.peak_strain && r.strain[i] < 0.6 * r.peak_strain) {
      n += 1, sx += r.strain[i], sy += r.stress[i], sxx += r.strain[i] * r.strain[i], sxy += r.strain[i] * r.stress[i];
    }
  r.slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  return r;
}

const std::filesystem::path ucs_example = test::source_dir / "examples" / "uniaxial_compression";

/// Runs a variant of the UCS example (its scene with replacements) into dir; returns the output.
test::CommandResult run_ucs_variant(const test::TempDir& dir, const std::vector<std::pair<std::string, std::string>>& changes) {
  auto all = changes;
  all.emplace_back("file = \"sample.geo\"", fmt::format("file = \"{}\"", (ucs_example / "sample.geo").string()));
  test::copy_with_replacements(ucs_example / "scene.toml", dir.path() / "scene.toml", all);
  return test::run_femdem(fmt::format("run '{}' --out '{}' --quiet", (dir.path() / "scene.toml").string(),
                                      (dir.path() / "out").string()));
}
}  // namespace

TEST_CASE("a homogeneous element follows the closed-form single-point response within 0.5 %", "[validation][softening]") {
  // one 1 cm Quad4 on rollers (left and bottom), the top pushed down slowly: every Gauss point
  // carries the same state, so the element's curve is the material point's
  Simulator<2, MohrCoulombSoftening> sim{structured_rectangle(Vec<2>(0.01, 0.01), 1, 1, CellShape::quad)};
  sim.set_material("body", MohrCoulombSoftening(seed_rock()));
  sim.fix("xmin", Axis::x);
  sim.fix("ymin", Axis::y);
  const Real speed = 5e-4;  // axial strain rate 0.05 /s
  sim.prescribe_velocity("ymax", Axis::y, -speed, 2e-4);
  sim.set_damping(LocalDamping{0.8});
  sim.use_automatic_time_step(0.9);
  const NodeId top = sim.mesh().group("ymax").nodes.front();
  Real worst = 0, at_strain = 0, largest_strain = 0;
  int past_peak = 0;
  const Real ucs = MohrCoulombSoftening(seed_rock()).unconfined_strength();
  sim.add_observer(every_steps(25), [&](const SimulatorView<2>& s) {
    const Real strain = -s.displacements()[std::size_t(top.value) * 2 + 1] / 0.01;
    const Real stress = -s.element_stress(ElementId{0})[1];
    const Real error = std::abs(stress - single_point_stress(strain)) / ucs;
    if (error > worst) worst = error, at_strain = strain;
    largest_strain = strain;
    past_peak += strain > 1.5 * ucs / E_plane;
  });
  sim.run_until(0.006 * 0.01 / speed);  // to 6e-3: C has fallen to a quarter
  WARN("single element: largest deviation " << worst * 100 << " % of the UCS at axial strain " << at_strain);
  CHECK(largest_strain > 0.0059);
  CHECK(past_peak > 100);
  CHECK(worst < 0.005);
  CHECK(sim.element_state_field(ElementId{0}, 0) > 0.005);  // e^ps on the softening branch
}

TEST_CASE("crack band: the dissipated energy is mesh-independent with it, proportional to h without",
          "[validation][softening]") {
  const Real G = 40;  // J/m²: the crack opens fully at 2 G / T0 = 80 µm
  std::vector<Real> with, without;
  for (Index nx : {10, 20, 40}) {
    const auto [w_band, peak_band] = pull_bar(nx, G);
    const auto [w_plain, peak_plain] = pull_bar(nx, 0);
    const Real h = 0.1 / Real(nx);
    WARN(fmt::format("h {:.4f} m: dissipated {:.4g} J/m² with the crack band (G_f {}), {:.4g} J/m² without "
                     "(T0 ē h / 2 = {:.4g}); peaks {:.4g} / {:.4g} MPa",
                     h, w_band, G, w_plain, 0.95 * T0 * 0.001 * h / 2, peak_band / 1e6, peak_plain / 1e6));
    with.push_back(w_band);
    without.push_back(w_plain);
    // the weak column alone softens: the dissipated energy is that of one band of elements
    CHECK(w_band == Approx(G).epsilon(0.10));
    CHECK(w_plain == Approx(0.95 * T0 * 0.001 * h / 2).epsilon(0.10));
    CHECK(peak_band == Approx(0.95 * T0).epsilon(0.03));
  }
  CHECK(*std::max_element(with.begin(), with.end()) / *std::min_element(with.begin(), with.end()) < 1.10);
  CHECK(without.front() / without.back() > 3);  // h ratio 4: unregularised energy goes with the mesh
}

TEST_CASE("a sliver row lowers the stable step, and the automatic step follows it", "[validation][softening]") {
  // 10 × 10 Tri3 cells on the unit square; in the second mesh one row is squeezed to 1/20 of its height
  auto squeeze = [](Real factor) {
    return [factor](const Vec<2>& X) {
      Vec<2> p = X;
      const Real row = 0.1;
      if (X[1] > 0.45 + 1e-9) p[1] = X[1] - row * (1 - factor);
      return p;
    };
  };
  const Mesh<2> regular = structured_rectangle(Vec<2>(1, 1), 10, 10, CellShape::triangle);
  const Mesh<2> sliver = structured_rectangle(Vec<2>(1, 1), 10, 10, CellShape::triangle, Vec<2>::Zero(), squeeze(0.05));
  const LinearElastic oracle(2700, E, nu);
  auto stable = [&](const Mesh<2>& m) {
    Simulator<2, MohrCoulombSoftening> sim{Mesh<2>(m)};
    sim.set_material("body", MohrCoulombSoftening(seed_rock()));
    sim.use_automatic_time_step(0.9);
    sim.prepare();
    CHECK(sim.time_step() == Approx(0.9 * sim.stable_time_step().dt).epsilon(1e-12));
    return sim.stable_time_step().dt;
  };
  const Real exact_regular = 2 / std::sqrt(test::assembled_max_eigenvalue<2>(regular, oracle, false));
  const Real exact_sliver = 2 / std::sqrt(test::assembled_max_eigenvalue<2>(sliver, oracle, false));
  const Real dt_regular = stable(regular), dt_sliver = stable(sliver);
  WARN(fmt::format("stable step: regular {:.4g} s (exact {:.4g}), sliver {:.4g} s (exact {:.4g})", dt_regular,
                   exact_regular, dt_sliver, exact_sliver));
  // the sliver's nodes keep the mass of their neighbours: the critical step falls as the square root
  // of the squeeze, √0.05 ≈ 0.22 (0.31 measured), and the bound falls with it
  CHECK(exact_sliver / exact_regular < 0.4);
  CHECK(dt_sliver / dt_regular < 0.4);
  for (auto [bound, exact] : {std::pair{dt_regular, exact_regular}, std::pair{dt_sliver, exact_sliver}}) {
    CHECK(bound <= exact);
    CHECK(bound > 0.7 * exact);
  }
  // the regular mesh's step on the sliver mesh is refused before it runs
  {
    Simulator<2, MohrCoulombSoftening> sim{Mesh<2>(sliver)};
    sim.set_material("body", MohrCoulombSoftening(seed_rock()));
    sim.set_time_step(0.9 * dt_regular);
    REQUIRE_THROWS_AS(sim.prepare(), NumericalError);
  }
  // and the automatic step runs the sliver mesh, yielding, without trouble
  Simulator<2, MohrCoulombSoftening> sim{Mesh<2>(sliver)};
  sim.set_material("body", MohrCoulombSoftening(seed_rock()));
  sim.fix("ymin", {Axis::x, Axis::y});
  sim.prescribe_velocity("ymax", Axis::y, -0.02, 1e-5);  // to 0.15 % axial strain: past the peak
  sim.set_damping(LocalDamping{0.8});
  sim.use_automatic_time_step(0.9);
  sim.prepare();
  for (int n = 0; n < 20000; ++n) sim.step();
  sim.request_energy();
  sim.step();
  CHECK(sim.energy().plastic > 0);
  CHECK(sim.energy().balance_error() < 1e-3);
}

TEST_CASE("seed uniaxial compression: peak within 3 % of the UCS, slope within 2 % of E/(1-nu^2), rate-independent",
          "[validation][softening][slow]") {
  test::TempDir dir("ucs"), half("ucs-half");
  const auto r = run_ucs_variant(dir, {});
  INFO(r.output);
  REQUIRE(r.status == 0);
  const Curve c = ucs_curve(dir.path() / "out");
  const Real ucs = 12.867e6;
  WARN(fmt::format("UCS example: peak {:.4f} MPa ({:+.2f} %), modulus {:.3f} GPa ({:+.2f} %)", c.peak / 1e6,
                   100 * (c.peak - ucs) / ucs, c.slope / 1e9, 100 * (c.slope - E_plane) / E_plane));
  CHECK(c.peak == Approx(ucs).epsilon(0.03));
  CHECK(c.slope == Approx(E_plane).epsilon(0.02));
  CHECK(c.stress.back() < 0.8 * c.peak);  // softened after the peak
  const std::string summary = test::read_text(dir.path() / "out" / "summary.json");
  CHECK_THAT(summary, Contains("\"warnings\": \"\""));
  // the failed elements became particles: the curve stays below its peak through the conversions
  // (no spike: a particle starts without overlap), and the ledger balances to 1 %
  const auto peak_at = std::size_t(std::max_element(c.stress.begin(), c.stress.end()) - c.stress.begin());
  const Real after = *std::max_element(c.stress.begin() + std::ptrdiff_t(peak_at) + 1, c.stress.end());
  const Real conversions = test::json_number(summary, "n_conversions"), balance = test::json_number(summary, "balance_error");
  WARN(fmt::format("{} conversions; largest stress after the peak {:.4f} MPa; balance error {:.3g}", conversions,
                   after / 1e6, balance));
  CHECK(conversions > 100);
  CHECK(after < c.peak);
  CHECK(balance <= 0.01);

  // halving the platen speed moves the peak by less than 1 %: the example's speed is quasi-static
  // (the peak comes before any conversion: the slower run keeps the failed elements, to save time)
  REQUIRE(run_ucs_variant(half, {{"y = -2.5e-3", "y = -1.25e-3"}, {"y = 2.5e-3", "y = 1.25e-3"},
                                 {"end_time = 0.0322", "end_time = 0.0644"}, {"history_interval = 5e-5", "history_interval = 1e-4"},
                                 {"rule = \"inscribed-particle\"", "rule = \"none\""}})
              .status == 0);
  const Real slower = ucs_curve(half.path() / "out").peak;
  WARN(fmt::format("peak {:.4f} MPa at 2.5 mm/s, {:.4f} MPa at 1.25 mm/s ({:+.3f} %)", c.peak / 1e6, slower / 1e6,
                   100 * (slower - c.peak) / c.peak));
  CHECK(std::abs(slower - c.peak) / c.peak < 0.01);
}

TEST_CASE("heterogeneous UCS (Weibull m = 4, gripping platens): a Y of particles, a weaker peak, balanced",
          "[validation][softening][slow]") {
  test::TempDir dir("ucs-heterogeneous");
  test::copy_with_replacements(ucs_example / "scene_heterogeneous.toml", dir.path() / "scene.toml",
                               {{"file = \"sample.geo\"", fmt::format("file = \"{}\"", (ucs_example / "sample.geo").string())}});
  const auto out = dir.path() / "out";
  const auto r = test::run_femdem(fmt::format("run '{}' --out '{}' --quiet", (dir.path() / "scene.toml").string(), out.string()));
  INFO(r.output);
  REQUIRE(r.status == 0);
  const Curve c = ucs_curve(out);
  const Real gripped_uniform = 12.590e6;  // scene_press.toml's peak (README)
  const std::string summary = test::read_text(out / "summary.json");
  const auto peak_at = std::size_t(std::max_element(c.stress.begin(), c.stress.end()) - c.stress.begin());
  const Real after = *std::max_element(c.stress.begin() + std::ptrdiff_t(peak_at) + 1, c.stress.end());
  const Real balance = test::json_number(summary, "balance_error");
  WARN(fmt::format("heterogeneous UCS: peak {:.4f} MPa ({:+.2f} % against the uniform rock's gripped 12.590), "
                   "{} conversions, largest after the peak {:.4f} MPa, balance {:.3g}",
                   c.peak / 1e6, 100 * (c.peak - gripped_uniform) / gripped_uniform,
                   test::json_number(summary, "n_conversions"), after / 1e6, balance));
  // the weak elements start yielding early: below the uniform sample's peak, yet far above the
  // weakest element's (the sample's strength is an average, not a weakest link)
  CHECK(c.peak < gripped_uniform);
  CHECK(c.peak > 0.9 * gripped_uniform);
  CHECK(c.slope == Approx(32.498e9).epsilon(0.02));  // elastic constants uniform: scene_press.toml's slope
  CHECK(after < c.peak);
  CHECK(balance <= 0.01);
  // plot.py's measure of the pattern: arms of conversions meet at a junction inside the sample
  // (one band through a point has two arms). The Y-type band: a Λ — an arm to the lower left and
  // one to the lower right, most of the conversions — and an arm rising from its apex. How the
  // rising band branches near the top is not a property of the rock: a change of round-off alone
  // (the order in which contact forces are summed) split it into two arms of 14 and 10 %.
  const auto p = test::run_command(fmt::format("{} '{}' '{}'", FEMDEM_SYSTEM_PYTHON, (ucs_example / "plot.py").string(), out.string()));
  INFO(p.output);
  REQUIRE(p.status == 0);
  const auto at = p.output.find(" arms of conversions meet at (");
  REQUIRE(at != std::string::npos);
  const int n_arms = std::stoi(p.output.substr(p.output.rfind(' ', at - 1) + 1));
  CHECK(n_arms >= 3);
  Real jx = 0, jy = 0;
  REQUIRE(std::sscanf(p.output.c_str() + at, " arms of conversions meet at (%lf, %lf) mm", &jx, &jy) == 2);
  Real lower_left = 0, lower_right = 0, rising = 0;  // the largest arm's share in each direction
  const std::size_t line_end = p.output.find('\n', at);
  for (std::size_t pos = p.output.find(" mm, at ", at) + 8; pos < line_end;) {
    Real azimuth = 0, share = 0;
    REQUIRE(std::sscanf(p.output.c_str() + pos, "%lf deg (%lf %%)", &azimuth, &share) == 2);
    Real& arm = azimuth < 180 ? rising : azimuth < 270 ? lower_left : lower_right;
    arm = std::max(arm, share);
    pos = p.output.find(", ", pos);
    pos = pos == std::string::npos ? line_end : pos + 2;
  }
  CHECK(lower_left >= 20);
  CHECK(lower_right >= 20);
  CHECK(lower_left + lower_right >= 50);
  CHECK(rising >= 8);
  CHECK(jx > 20);
  CHECK(jx < 80);
  CHECK(jy > 20);
  CHECK(jy < 180);
  CHECK(std::filesystem::exists(out / "failed_elements.png"));
}

TEST_CASE("loading 20x too fast raises the apparent peak, and the driver says so", "[validation][softening]") {
  test::TempDir dir("ucs-fast");
  const auto r = run_ucs_variant(dir, {{"y = -2.5e-3", "y = -5e-2"}, {"y = 2.5e-3", "y = 5e-2"},
                                       {"end_time = 0.0322", "end_time = 0.00161"},
                                       {"history_interval = 5e-5", "history_interval = 2.5e-6"},
                                       {"vtk_interval = 0.004", "vtk_interval = 0.0004"},
                                       {"ramp_time = 2e-4", "ramp_time = 1e-5"}, {"ramp_time = 2e-4", "ramp_time = 1e-5"}});
  REQUIRE(r.status == 0);  // a warning, not a failure: the run is valid dynamics
  CHECK_THAT(r.output, Contains("warning") && Contains("too fast"));
  CHECK_THAT(test::read_text(dir.path() / "out" / "summary.json"), Contains("too fast for a quasi-static result"));
  const Curve c = ucs_curve(dir.path() / "out");
  WARN(fmt::format("20x faster: apparent peak {:.4f} MPa ({:+.2f} % above the UCS)", c.peak / 1e6,
                   100 * (c.peak - 12.867e6) / 12.867e6));
  CHECK(c.peak > 1.02 * 12.867e6);
}
