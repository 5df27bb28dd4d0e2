#include "femdem/io/scene.hpp"

#include "femdem/core/checkpoint.hpp"
#include "femdem/core/error.hpp"
#include "femdem/io/input_file.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

namespace femdem::io {

namespace {

// The ranges of the physical parameters a scene may give (SI). Wide enough for every solid and
// for mass scaling (density × 1e8), narrow enough that no arithmetic of the model overflows.
constexpr Real min_density = 1e-1, max_density = 1e12;              // kg/m^3
constexpr Real min_modulus = 1, max_modulus = 1e14;                 // Pa
constexpr Real min_wave_speed = 1e-3, max_wave_speed = 1e5;         // m/s
constexpr Real min_contact_stiffness = 1, max_contact_stiffness = 1e19;  // Pa/m

/// The keys of model = "mohr-coulomb-softening" (refused for other models).
constexpr const char* mohr_coulomb_keys[] = {
    "cohesion",           "tensile_strength",      "friction_angle",          "dilation_angle",
    "shear_strain_limit", "tensile_strain_limit",  "shear_fracture_energy",   "tensile_fracture_energy",
    "cohesion_table",     "friction_table",        "dilation_table",          "tension_table",
    "strength_weibull_modulus", "strength_seed"};

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string type_name(const toml::node& n) {
  if (n.is_string()) return "a string";
  if (n.is_integer()) return "an integer";
  if (n.is_floating_point()) return "a number";
  if (n.is_boolean()) return "a boolean";
  if (n.is_array()) return "an array";
  if (n.is_table()) return "a table";
  return "a date or time";
}

/// One TOML table of the scene: typed reads with file:line errors, and a final check that
/// no key was left unread (an unknown or misspelt key).
class Section {
 public:
  /// Rejects unknown keys at once, so that a misspelt key is reported as such (and not as the
  /// missing key it was meant to be).
  Section(const toml::table& t, std::string name, const std::filesystem::path& file, std::vector<std::string> known)
      : t_(t), name_(std::move(name)), file_(file.string()), known_(std::move(known)) {
    reject_unknown_keys();
  }

  [[nodiscard]] std::string where(const toml::node* n = nullptr) const {
    const auto& src = n ? n->source() : t_.source();
    return src.begin.line ? fmt::format("{}:{}", file_, src.begin.line) : file_;
  }
  [[nodiscard]] int line() const { return int(t_.source().begin.line); }
  [[nodiscard]] bool has(std::string_view key) const { return t_.contains(key); }

  [[noreturn]] void fail(const toml::node* n, std::string_view key, const std::string& what, const std::string& fix) const {
    throw InputError(where(n), fmt::format("{} {}: {}", name_, key, what), fix);
  }

  const toml::node* node(std::string_view key) const { return t_.get(key); }

  std::optional<Real> number(std::string_view key) {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    if (!n->is_number()) fail(n, key, fmt::format("must be a number, not {}", type_name(*n)), "write e.g. 2.5e9 (no quotes)");
    const Real v = n->is_integer() ? Real(*n->value<std::int64_t>()) : *n->value<double>();
    if (!std::isfinite(v)) fail(n, key, "must be finite", "give a finite number");
    return v;
  }
  Real number(std::string_view key, Real fallback) { return number(key).value_or(fallback); }
  Real required_number(std::string_view key, const std::string& fix) {
    const auto v = number(key);
    if (!v) throw InputError(where(), fmt::format("{} lacks the key '{}'", name_, key), fix);
    return *v;
  }
  Real positive(std::string_view key, const std::string& fix) {
    const Real v = required_number(key, fix);
    if (!(v > 0)) fail(node(key), key, fmt::format("must be positive (got {})", v), fix);
    return v;
  }
  /// A required positive number within [lo, hi]: the range of real materials (SI), outside which
  /// the model's arithmetic under- or overflows long before it means anything.
  Real within(std::string_view key, Real lo, Real hi, const std::string& what, const std::string& fix) {
    const Real v = positive(key, fix);
    if (v < lo || v > hi)
      fail(node(key), key, fmt::format("= {:g} lies outside {} ({:g} to {:g})", v, what, lo, hi), fix);
    return v;
  }
  Real non_negative(std::string_view key, Real fallback, const std::string& fix) {
    const auto v = number(key);
    if (v && *v < 0) fail(node(key), key, fmt::format("must not be negative (got {})", *v), fix);
    return v.value_or(fallback);
  }

  std::optional<long> integer(std::string_view key) {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    if (!n->is_integer()) fail(n, key, fmt::format("must be an integer, not {}", type_name(*n)), "write e.g. 1000");
    return long(*n->value<std::int64_t>());
  }

  std::optional<std::string> string(std::string_view key) {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    if (!n->is_string()) fail(n, key, fmt::format("must be a string, not {}", type_name(*n)), "write it in quotes");
    return std::string(*n->value<std::string_view>());
  }
  std::string required_string(std::string_view key, const std::string& fix) {
    const auto v = string(key);
    if (!v) throw InputError(where(), fmt::format("{} lacks the key '{}'", name_, key), fix);
    return *v;
  }
  std::string choice(std::string_view key, std::string fallback, const std::vector<std::string>& options) {
    const auto v = string(key);
    if (!v) return fallback;
    if (std::find(options.begin(), options.end(), *v) == options.end()) {
      std::string list;
      for (const auto& o : options) list += (list.empty() ? "\"" : ", \"") + o + "\"";
      fail(node(key), key, fmt::format("unknown value \"{}\"", *v), "use one of " + list);
    }
    return *v;
  }

  std::optional<bool> boolean(std::string_view key) {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    if (!n->is_boolean()) fail(n, key, fmt::format("must be true or false, not {}", type_name(*n)), "write true or false");
    return *n->value<bool>();
  }

  /// An array of exactly `dim` numbers, as a 3-array padded with zeros.
  std::optional<std::array<Real, 3>> vector(std::string_view key, int dim) {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    const toml::array* a = n->as_array();
    const std::string fix = dim == 2 ? "write [x, y]" : "write [x, y, z]";
    if (!a) fail(n, key, fmt::format("must be an array of {} numbers, not {}", dim, type_name(*n)), fix);
    if (int(a->size()) != dim) fail(n, key, fmt::format("must have {} components in a {}D model (got {})", dim, dim, a->size()), fix);
    std::array<Real, 3> v{};
    for (std::size_t k = 0; k < a->size(); ++k) {
      const toml::node& e = *a->get(k);
      if (!e.is_number()) fail(n, key, fmt::format("component {} is {}, not a number", k + 1, type_name(e)), fix);
      v[k] = e.is_integer() ? Real(*e.value<std::int64_t>()) : *e.value<double>();
      if (!std::isfinite(v[k])) fail(n, key, "components must be finite", fix);
    }
    return v;
  }

  /// An array of [x, y] pairs with strictly increasing x (a piecewise-linear table).
  std::vector<std::pair<Real, Real>> table_points(std::string_view key) {
    std::vector<std::pair<Real, Real>> out;
    const toml::node* n = node(key);
    if (!n) return out;
    const std::string fix = "write [[0.0, 3e6], [0.005, 1e6], [0.01, 0.0]]: (plastic strain, value) pairs";
    const toml::array* a = n->as_array();
    if (!a || a->empty()) fail(n, key, "must be a non-empty array of [x, y] pairs", fix);
    for (const auto& e : *a) {
      const toml::array* pair = e.as_array();
      if (!pair || pair->size() != 2 || !pair->get(0)->is_number() || !pair->get(1)->is_number())
        fail(n, key, "holds an entry that is not a pair of numbers", fix);
      auto num = [](const toml::node& x) { return x.is_integer() ? Real(*x.value<std::int64_t>()) : *x.value<double>(); };
      out.emplace_back(num(*pair->get(0)), num(*pair->get(1)));
      if (out.size() > 1 && !(out.back().first > out[out.size() - 2].first))
        fail(n, key, "x values must increase strictly", fix);
    }
    return out;
  }

  /// A sub-table read by its own Section (e.g. velocity = { y = -0.05 }).
  const toml::table* table(std::string_view key) {
    const toml::node* n = node(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail(n, key, fmt::format("must be a table, not {}", type_name(*n)), "write e.g. { x = 0.0, y = -0.05 }");
    return n->as_table();
  }

  /// The line of a key (of the table when the key is absent).
  [[nodiscard]] int line_of(std::string_view key) const {
    const toml::node* n = t_.get(key);
    return int((n ? n->source() : t_.source()).begin.line);
  }

 private:
  void reject_unknown_keys() const {
    for (const auto& [k, v] : t_) {
      const std::string key(k.str());
      if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
      std::string best;
      std::size_t best_d = 99;
      for (const auto& cand : known_) {
        const std::size_t d = edit_distance(key, cand);
        if (d < best_d) best_d = d, best = cand;
      }
      std::string list;
      for (const auto& c : known_) list += (list.empty() ? "" : ", ") + c;
      const std::string fix = best_d <= std::max<std::size_t>(2, key.size() / 3)
                                  ? fmt::format("did you mean '{}'?", best)
                                  : fmt::format("the keys of {} are: {}", name_, list);
      throw InputError(where(&v), fmt::format("unknown key '{}' in {}", key, name_), fix);
    }
  }

  const toml::table& t_;
  std::string name_;
  std::string file_;
  std::vector<std::string> known_;
};

/// The tables of an array of tables ([[material]]), with a clear error for a plain value.
std::vector<const toml::table*> tables_of(const toml::table& root, std::string_view key, const std::string& file) {
  std::vector<const toml::table*> out;
  const toml::node* n = root.get(key);
  if (!n) return out;
  if (const toml::table* t = n->as_table()) {
    out.push_back(t);
    return out;
  }
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables())
    throw InputError(fmt::format("{}:{}", file, n->source().begin.line),
                     fmt::format("'{}' must be a table ([[{}]])", key, key), fmt::format("write [[{}]] on its own line, then its keys", key));
  for (const auto& e : *a) out.push_back(e.as_table());
  return out;
}

int axis_of(const std::string& s) { return s == "x" ? 0 : (s == "y" ? 1 : (s == "z" ? 2 : -1)); }

}  // namespace

Scene parse_scene(std::string_view text, const std::filesystem::path& file) {
  Scene sc;
  sc.file = file;
  sc.directory = file.has_parent_path() ? std::filesystem::absolute(file).parent_path() : std::filesystem::current_path();
  const std::string fname = file.string();
  toml::table root;
  try {
    root = toml::parse(text, fname);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}", fname, e.source().begin.line), fmt::format("not valid TOML: {}", e.description()),
                     "correct the syntax (strings in quotes, one key = value per line)");
  }
  const std::vector<std::string> sections{"model", "mesh", "crack", "material", "boundary", "initial_stress", "particles",
                                          "wall", "contact", "conversion", "damping", "time", "output", "probe", "checks"};
  Section top(root, "the scene", file, sections);
  auto abs_path = [&](const std::string& p) {
    const std::filesystem::path q(p);
    return q.is_absolute() ? q : sc.directory / q;
  };

  // [model]
  if (const toml::table* t = top.table("model")) {
    Section s(*t, "[model]", file, {"dimension", "plane", "thickness", "gravity"});
    if (const auto d = s.integer("dimension")) {
      if (*d != 2 && *d != 3) s.fail(s.node("dimension"), "dimension", fmt::format("must be 2 or 3 (got {})", *d), "write dimension = 2 or 3");
      sc.dimension = int(*d);
    }
    const std::string plane = s.choice("plane", "strain", {"strain", "stress"});
    sc.plane = plane == "strain" ? Plane::strain : Plane::stress;
    if (sc.dimension == 3 && (s.has("plane") || s.has("thickness")))
      s.fail(s.node(s.has("plane") ? "plane" : "thickness"), s.has("plane") ? "plane" : "thickness", "applies to 2D models only",
             "remove it from a 3D scene");
    sc.thickness = s.has("thickness") ? s.positive("thickness", "give the out-of-plane thickness in m") : 1.0;
    if (const auto g = s.vector("gravity", sc.dimension)) sc.gravity = *g;
  }
  const int dim = sc.dimension;

  // [mesh]
  if (const toml::table* t = top.table("mesh")) {
    Section s(*t, "[mesh]", file, {"file"});
    sc.mesh_file = abs_path(s.required_string("file", "give the .msh or .geo file, relative to the scene"));
  }
  for (const toml::table* t : tables_of(root, "crack", fname)) {
    Section s(*t, "[[crack]]", file, {"from", "to"});
    SceneCrack c;
    c.line = s.line();
    const auto from = s.vector("from", dim), to = s.vector("to", dim);
    if (!from || !to) throw InputError(s.where(), "[[crack]] needs 'from' and 'to'", "give the crack's end points");
    c.from = *from;
    c.to = *to;
    sc.cracks.push_back(c);
  }

  // [[material]]
  for (const toml::table* t : tables_of(root, "material", fname)) {
    std::vector<std::string> keys{"group", "model", "density", "young_modulus", "poisson_ratio", "gravity"};
    keys.insert(keys.end(), std::begin(mohr_coulomb_keys), std::end(mohr_coulomb_keys));
    Section s(*t, "[[material]]", file, keys);
    SceneMaterial m;
    m.line = s.line_of("group");
    m.group = s.required_string("group", "name the physical group of elements this material fills");
    m.model = s.choice("model", "linear-elastic", {"linear-elastic", "mohr-coulomb-softening"});
    m.gravity = s.boolean("gravity").value_or(true);
    m.density = s.within("density", min_density, max_density, "the densities of solids, mass scaling included",
                         "give the mass density in kg/m^3 (e.g. 2700)");
    m.young_modulus = s.within("young_modulus", min_modulus, max_modulus, "the moduli of solids (diamond: 1.2e12 Pa)",
                               "give Young's modulus in Pa (e.g. 30e9)");
    m.poisson_ratio = s.required_number("poisson_ratio", "give Poisson's ratio (e.g. 0.25)");
    if (!(m.poisson_ratio > -1 && m.poisson_ratio < 0.5))
      s.fail(s.node("poisson_ratio"), "poisson_ratio", fmt::format("must lie in (-1, 0.5) (got {})", m.poisson_ratio),
             "0.5 is incompressible, which explicit elements cannot represent: use at most 0.49");
    {  // the P-wave speed sets the stable step: outside this range the step is absurd (1e149 s, or 1e-20 s)
      const Real nu = m.poisson_ratio;
      const Real cp = std::sqrt(m.young_modulus * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) / m.density);
      if (!(cp >= min_wave_speed && cp <= max_wave_speed))
        s.fail(s.node("young_modulus"), "young_modulus",
               fmt::format("and density = {:g} give a P-wave speed of {:.3g} m/s, outside {:g} to {:g} m/s (rock: 2000 to "
                           "6000 m/s)",
                           m.density, cp, min_wave_speed, max_wave_speed),
               "check the units of young_modulus (Pa) and density (kg/m^3)");
    }
    for (const auto& other : sc.materials)
      if (other.group == m.group)
        throw InputError(fmt::format("{}:{}", fname, m.line),
                         fmt::format("[[material]] group '{}' is given a material a second time (the first at line {})",
                                     m.group, other.line),
                         "give each group one [[material]]: remove or merge one of the two tables");
    if (m.model == "mohr-coulomb-softening") {
      m.cohesion = s.non_negative("cohesion", 0, "give the cohesion in Pa");
      m.tensile_strength = s.non_negative("tensile_strength", 0, "give the tensile strength in Pa");
      m.friction_angle = s.required_number("friction_angle", "give the friction angle in degrees");
      m.dilation_angle = s.number("dilation_angle", 0);
      if (!(m.friction_angle >= 0 && m.friction_angle < 90))
        s.fail(s.node("friction_angle"), "friction_angle", fmt::format("must lie in [0, 90) degrees (got {})", m.friction_angle),
               "give the angle in degrees");
      if (!(m.dilation_angle >= 0 && m.dilation_angle <= m.friction_angle))
        s.fail(s.node("dilation_angle"), "dilation_angle",
               fmt::format("must lie in [0, friction_angle] (got {})", m.dilation_angle), "give the angle in degrees");
      m.shear_fracture_energy = s.non_negative("shear_fracture_energy", 0, "give the shear fracture energy in J/m^2");
      m.tensile_fracture_energy = s.non_negative("tensile_fracture_energy", 0, "give the tensile fracture energy in J/m^2");
      if (m.shear_fracture_energy == 0 || s.has("shear_strain_limit"))
        m.shear_strain_limit = s.positive("shear_strain_limit", "give the limit of e^ps (e.g. 0.01)");
      if (m.tensile_fracture_energy == 0 || s.has("tensile_strain_limit"))
        m.tensile_strain_limit = s.positive("tensile_strain_limit", "give the limit of e^pt (e.g. 0.001)");
      m.cohesion_table = s.table_points("cohesion_table");
      m.friction_table = s.table_points("friction_table");
      m.dilation_table = s.table_points("dilation_table");
      m.tension_table = s.table_points("tension_table");
      m.strength_weibull_modulus = s.non_negative("strength_weibull_modulus", 0, "give the Weibull modulus m, e.g. 4");
      if (m.strength_weibull_modulus != 0 && m.strength_weibull_modulus < 1)
        s.fail(s.node("strength_weibull_modulus"), "strength_weibull_modulus",
               fmt::format("must be 0 (a uniform material) or at least 1 (got {})", m.strength_weibull_modulus),
               "below 1 the most likely strength is zero; rock is usually modelled with m between 2 and 10");
      if (const auto seed = s.integer("strength_seed")) {
        if (*seed < 0) s.fail(s.node("strength_seed"), "strength_seed", fmt::format("must not be negative (got {})", *seed), "give e.g. 1");
        if (m.strength_weibull_modulus == 0)
          s.fail(s.node("strength_seed"), "strength_seed", "draws nothing without strength_weibull_modulus",
                 "give strength_weibull_modulus (e.g. 4), or remove the seed");
        m.strength_seed = std::uint64_t(*seed);
      }
    } else {
      for (const char* k : mohr_coulomb_keys)
        if (s.has(k))
          s.fail(s.node(k), k, "belongs to model = \"mohr-coulomb-softening\"", "remove it, or set that model");
    }
    sc.materials.push_back(m);
  }

  // [[boundary]]
  for (const toml::table* t : tables_of(root, "boundary", fname)) {
    Section s(*t, "[[boundary]]", file, {"group", "fix", "velocity", "ramp_time", "traction", "pressure"});
    SceneBoundary b;
    b.line = s.line_of("group");
    b.group = s.required_string("group", "name the physical group the condition applies to");
    if (const toml::node* n = s.node("fix")) {
      const toml::array* a = n->as_array();
      if (!a) s.fail(n, "fix", fmt::format("must be an array of axis names, not {}", type_name(*n)), "write fix = [\"x\", \"y\"]");
      for (const auto& e : *a) {
        const int ax = e.is_string() ? axis_of(std::string(*e.value<std::string_view>())) : -1;
        if (ax < 0 || ax >= dim)
          s.fail(n, "fix", "holds something that is not an axis of the model",
                 dim == 2 ? "write fix = [\"x\"], [\"y\"] or [\"x\", \"y\"]" : "use axis names \"x\", \"y\", \"z\"");
        b.fix.push_back(ax);
      }
    }
    if (const toml::table* v = s.table("velocity")) {
      Section vs(*v, "[[boundary]] velocity", file, dim == 2 ? std::vector<std::string>{"x", "y"} : std::vector<std::string>{"x", "y", "z"});
      for (int k = 0; k < dim; ++k) b.velocity[std::size_t(k)] = vs.number(std::string(1, char('x' + k)));
    }
    b.ramp_time = s.non_negative("ramp_time", 0, "give the ramp duration in s");
    b.traction = s.vector("traction", dim);
    b.pressure = s.number("pressure");
    for (int ax : b.fix)
      if (b.velocity[std::size_t(ax)])
        s.fail(s.node("velocity"), "velocity", fmt::format("prescribes axis {} which 'fix' already holds", char('x' + ax)),
               "fix an axis or prescribe its velocity, not both");
    if (b.traction && b.pressure)
      s.fail(s.node("pressure"), "pressure", "and a traction on the same table", "use two [[boundary]] tables");
    const bool any_velocity = std::any_of(b.velocity.begin(), b.velocity.end(), [](const auto& o) { return o.has_value(); });
    if (b.fix.empty() && !any_velocity && !b.traction && !b.pressure)
      throw InputError(s.where(), fmt::format("[[boundary]] on group '{}' prescribes nothing", b.group),
                       "give fix, velocity, traction or pressure");
    sc.boundaries.push_back(b);
  }

  // [[initial_stress]] (femdem's addition)
  for (const toml::table* t : tables_of(root, "initial_stress", fname)) {
    Section s(*t, "[[initial_stress]]", file, {"group", "stress"});
    SceneInitialStress is;
    is.line = s.line_of("group");
    is.group = s.required_string("group", "name the element group");
    const toml::table* st = s.table("stress");
    if (!st) throw InputError(s.where(), "[[initial_stress]] lacks 'stress'", "write stress = { xx = -1e6, yy = -2e6 }");
    const std::vector<std::string> comps = dim == 2 ? std::vector<std::string>{"xx", "yy", "zz", "xy"}
                                                    : std::vector<std::string>{"xx", "yy", "zz", "xy", "yz", "xz"};
    Section ss(*st, "[[initial_stress]] stress", file, comps);
    for (std::size_t k = 0; k < comps.size(); ++k) is.stress[k] = ss.number(comps[k], 0);
    sc.initial_stresses.push_back(is);
  }

  // [[particles]]
  for (const toml::table* t : tables_of(root, "particles", fname)) {
    Section s(*t, "[[particles]]", file, {"file", "generate", "density"});
    SceneParticles p;
    p.line = s.line();
    p.density = s.within("density", min_density, max_density, "the densities of solids, mass scaling included",
                         "give the particles' density in kg/m^3");
    const auto f = s.string("file");
    const toml::table* g = s.table("generate");
    if (f.has_value() == (g != nullptr))
      throw InputError(s.where(), "[[particles]] needs exactly one of 'file' and 'generate'",
                       "give a CSV file (file = \"particles.csv\") or a generator table");
    if (f) p.file = abs_path(*f);
    if (g) {
      Section gs(*g, "[[particles]] generate", file, {"box_min", "box_max", "radius_min", "radius_max", "count", "seed"});
      p.generated = true;
      const auto lo = gs.vector("box_min", dim), hi = gs.vector("box_max", dim);
      if (!lo || !hi) throw InputError(gs.where(), "generate needs box_min and box_max", "give the box's corners");
      p.box_min = *lo;
      p.box_max = *hi;
      p.radius_min = gs.positive("radius_min", "give the smallest radius in m");
      p.radius_max = gs.positive("radius_max", "give the largest radius in m");
      if (p.radius_max < p.radius_min)
        gs.fail(gs.node("radius_max"), "radius_max", "is smaller than radius_min", "swap them");
      const auto c = gs.integer("count");
      if (!c || *c < 1) throw InputError(gs.where(), "generate needs a positive 'count'", "give the number of particles");
      p.count = *c;
      p.seed = gs.integer("seed").value_or(1);
    }
    sc.particles.push_back(p);
  }

  // [[wall]]
  for (const toml::table* t : tables_of(root, "wall", fname)) {
    Section s(*t, "[[wall]]", file, {"point", "normal"});
    SceneWall w;
    w.line = s.line();
    const auto point = s.vector("point", dim), normal = s.vector("normal", dim);
    if (!point || !normal)
      throw InputError(s.where(), "[[wall]] needs 'point' and 'normal'",
                       "give a point of the plane and its normal towards the particles, e.g. normal = [0, 1]");
    w.point = *point;
    w.normal = *normal;
    Real length2 = 0;
    for (Real c : w.normal) length2 += c * c;
    if (!(length2 > 0) || !std::isfinite(length2))
      s.fail(s.node("normal"), "normal", "must be a finite non-zero vector", "give the direction towards the particles");
    sc.walls.push_back(w);
  }

  // [contact]
  if (const toml::table* t = top.table("contact")) {
    Section s(*t, "[contact]", file,
              {"normal_stiffness", "shear_stiffness", "friction_angle", "cohesion", "tensile_strength", "damping_ratio",
               "skin", "dashpot_may_pull", "face_contact", "allow_initial_overlap", "steps_per_collision"});
    SceneContact c;
    c.line = s.line();
    c.normal_stiffness = s.within("normal_stiffness", min_contact_stiffness, max_contact_stiffness,
                                  "the stiffnesses per area of contacts (about E / h: 1e13 Pa/m for rock and 3 mm)",
                                  "give the normal stiffness per unit area in Pa/m");
    c.shear_stiffness = s.non_negative("shear_stiffness", 0, "give the shear stiffness per unit area in Pa/m");
    if (c.shear_stiffness > max_contact_stiffness)
      s.fail(s.node("shear_stiffness"), "shear_stiffness", fmt::format("= {:g} exceeds {:g} Pa/m", c.shear_stiffness, max_contact_stiffness),
             "give the shear stiffness per unit area in Pa/m, of the order of the normal one");
    c.allow_initial_overlap = s.boolean("allow_initial_overlap").value_or(false);
    if (s.has("steps_per_collision"))
      c.steps_per_collision = s.non_negative("steps_per_collision", -1,
                                             "give the steps per contact duration (0: the stable step only)");
    c.friction_angle = s.non_negative("friction_angle", 0, "give the friction angle in degrees");
    c.cohesion = s.non_negative("cohesion", 0, "give the cohesion in Pa");
    c.tensile_strength = s.non_negative("tensile_strength", 0, "give the tensile strength in Pa");
    c.damping_ratio = s.non_negative("damping_ratio", 0, "give the fraction of critical damping (0 to 1)");
    c.skin = s.non_negative("skin", 0, "give the broad phase's Verlet margin in m (0: a quarter of the mean radius)");
    c.dashpot_may_pull = s.boolean("dashpot_may_pull").value_or(false);
    c.face_contact = s.boolean("face_contact");
    if (c.friction_angle >= 90) s.fail(s.node("friction_angle"), "friction_angle", "must be below 90 degrees", "give degrees");
    if (c.damping_ratio >= 1) s.fail(s.node("damping_ratio"), "damping_ratio", "must lie in [0, 1)", "give a fraction of critical");
    sc.contact = c;
  }

  // [conversion]
  if (const toml::table* t = top.table("conversion")) {
    Section s(*t, "[conversion]", file, {"rule", "release_time"});
    sc.conversion_rule = s.choice("rule", "none", {"none", "delete", "inscribed-particle", "particle-cluster"});
    // (kept with rule = "none", where nothing converts: switching the rule is a one-line change)
    sc.release_time = s.non_negative("release_time", 0, "give seconds (0: a converted element's forces vanish at once)");
  }

  // [damping]
  if (const toml::table* t = top.table("damping")) {
    Section s(*t, "[damping]", file, {"type", "alpha", "ratio", "frequency", "particles"});
    sc.damping = s.choice("type", "none", {"local", "viscous", "none"});
    sc.damp_particles = s.boolean("particles").value_or(true);
    if (sc.damping == "local") {
      sc.damping_alpha = s.number("alpha", 0.8);
      if (!(sc.damping_alpha >= 0 && sc.damping_alpha < 1))
        s.fail(s.node("alpha"), "alpha", fmt::format("must lie in [0, 1) (got {})", sc.damping_alpha), "0.8 is usual for quasi-static runs");
    } else if (sc.damping == "viscous") {
      sc.damping_ratio = s.positive("ratio", "give the fraction of critical damping, e.g. ratio = 0.05");
      sc.damping_frequency = s.positive("frequency", "give the frequency (Hz) damped at that ratio");
    }
    for (const char* k : {"alpha", "ratio", "frequency"})
      if (s.has(k) && !((sc.damping == "local" && std::string(k) == "alpha") ||
                        (sc.damping == "viscous" && std::string(k) != "alpha")))
        s.fail(s.node(k), k, fmt::format("does not apply to type = \"{}\"", sc.damping),
               "local damping takes alpha; viscous damping takes ratio and frequency");
  }

  // [time]
  {
    const toml::table* t = top.table("time");
    if (!t) throw InputError(fname, "the scene has no [time] section", "add [time] with end_time = ... or steps = ...");
    Section s(*t, "[time]", file, {"end_time", "steps", "dt", "safety"});
    if (s.has("end_time")) sc.end_time = s.positive("end_time", "give the simulated duration in s");
    if (const auto n = s.integer("steps")) {
      if (*n < 1) s.fail(s.node("steps"), "steps", "must be at least 1", "give the number of steps");
      sc.steps = *n;
    }
    if (sc.end_time.has_value() == sc.steps.has_value())
      throw InputError(s.where(), "[time] needs exactly one of end_time and steps", "give end_time = 0.004 or steps = 1000");
    if (const toml::node* n = s.node("dt")) {
      if (n->is_string()) {
        if (*n->value<std::string_view>() != "auto") s.fail(n, "dt", "must be \"auto\" or a number", "write dt = \"auto\"");
      } else if (n->is_number()) {
        sc.dt = s.number("dt");
        if (!(*sc.dt > 0)) s.fail(n, "dt", "must be positive", "give the step in s, or \"auto\"");
      } else {
        s.fail(n, "dt", fmt::format("must be \"auto\" or a number, not {}", type_name(*n)), "write dt = \"auto\"");
      }
    }
    sc.safety = s.number("safety", 0.5);
    if (!(sc.safety > 0 && sc.safety <= 1))
      s.fail(s.node("safety"), "safety", fmt::format("must lie in (0, 1] (got {})", sc.safety), "0.5 is a robust choice");
  }

  // [output]
  sc.output_directory = sc.directory / "out";
  if (const toml::table* t = top.table("output")) {
    Section s(*t, "[output]", file, {"directory", "vtk_interval", "history_interval", "checkpoint_interval", "checkpoint_keep"});
    if (const auto d = s.string("directory")) sc.output_directory = abs_path(*d);
    sc.vtk_interval = s.non_negative("vtk_interval", 0, "give the interval in s of simulated time (0: the last state only)");
    if (s.has("history_interval")) sc.history_interval = s.positive("history_interval", "give the interval in s");
    sc.checkpoint_interval =
        s.non_negative("checkpoint_interval", 0, "give the interval in s of simulated time between checkpoints (0: none)");
    if (const auto keep = s.integer("checkpoint_keep")) {
      if (*keep < 1 || *keep > 1000)
        s.fail(s.node("checkpoint_keep"), "checkpoint_keep", fmt::format("must lie in 1 to 1000 (got {})", *keep),
               "keep e.g. 2 checkpoints (the last one and its predecessor, in case the last is cut short)");
      sc.checkpoint_keep = *keep;
    }
  }

  // [[probe]]
  for (const toml::table* t : tables_of(root, "probe", fname)) {
    Section s(*t, "[[probe]]", file, {"name", "group", "quantity"});
    SceneProbe p;
    p.line = s.line_of("name");
    p.name = s.required_string("name", "name the probe (a history.csv column)");
    p.group = s.required_string("group", "name the group it measures");
    p.quantity = s.required_string("quantity", "e.g. reaction_y or displacement_x");
    for (const auto& q : sc.probes)
      if (q.name == p.name) s.fail(s.node("name"), "name", fmt::format("'{}' is used by another probe", p.name), "give probes distinct names");
    if (p.name.find_first_of(",\"\n") != std::string::npos)
      s.fail(s.node("name"), "name", "contains a comma, quote or line break", "use letters, digits and _");
    sc.probes.push_back(p);
  }

  // [checks] (femdem's addition)
  if (const toml::table* t = top.table("checks")) {
    Section s(*t, "[checks]", file, {"energy_tolerance", "energy_interval", "time_step_interval", "enforce_stable_step"});
    sc.energy_tolerance = s.number("energy_tolerance", 0.1);
    if (!(sc.energy_tolerance > 0)) s.fail(s.node("energy_tolerance"), "energy_tolerance", "must be positive", "e.g. 0.1");
    sc.energy_interval = s.integer("energy_interval").value_or(100);
    sc.time_step_interval = s.integer("time_step_interval").value_or(1000);
    if (sc.energy_interval < 1 || sc.time_step_interval < 1)
      throw InputError(s.where(), "[checks] intervals must be at least 1 step", "e.g. 100");
    sc.enforce_stable_step = s.boolean("enforce_stable_step").value_or(true);
  }
  if (!sc.mesh_file && sc.particles.empty())
    throw InputError(fname, "the scene has neither a [mesh] nor [[particles]]", "give a mesh file, particles, or both");
  for (const auto& [key, node] : root) {
    const std::string name(key.str());
    if (name == "output") continue;
    std::ostringstream text;
    std::string label = node.is_array() ? "[[" + name + "]]" : "[" + name + "]";
    if (name == "time" && node.is_table()) {
      toml::table t = *node.as_table();
      t.erase("end_time");
      t.erase("steps");
      text << t;
      label += " (but end_time and steps)";
    } else if (node.is_table()) {
      text << *node.as_table();
    } else if (node.is_array()) {
      text << *node.as_array();
    } else {
      text << name;
    }
    sc.table_digests.emplace_back(label, fmt::format("{:016x}", detail::fnv1a(text.str())));
  }
  return sc;
}

Scene read_scene(const std::filesystem::path& file) {
  return parse_scene(read_input_file(file, scene_file), file);
}

}  // namespace femdem::io
