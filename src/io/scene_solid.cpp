// The scene's solid tables: [model], [mesh], [[crack]], [[material]], [[boundary]],
// [[initial_stress]] (scene_table.hpp).
#include "scene_table.hpp"

#include "femdem/material/linear_elastic.hpp"
#include "femdem/material/mohr_coulomb_softening.hpp"

namespace femdem::io::scene_reader {

void read_model(const SceneSource& src, Scene& sc) {
  if (const toml::table* t = src.top.table("model")) {
    Section s(*t, "[model]", src.file, {"dimension", "plane", "thickness", "gravity"});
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
}

void read_mesh(const SceneSource& src, Scene& sc) {
  const int dim = sc.dimension;
  if (const toml::table* t = src.top.table("mesh")) {
    Section s(*t, "[mesh]", src.file, {"file", "hexahedra", "hourglass"});
    sc.mesh_file = src.absolute(sc.directory, s.required_string("file", "give the .msh or .geo file, relative to the scene"));
    const std::string hexahedra = s.choice("hexahedra", "reduced", {"reduced", "full"});
    sc.hexahedra = hexahedra == "reduced" ? HexIntegration::reduced : HexIntegration::full;
    if (s.has("hourglass")) {
      sc.hourglass = s.required_number("hourglass", "give the hourglass coefficient, e.g. 0.05");
      if (!(sc.hourglass > 0 && sc.hourglass <= 1))
        s.fail(s.node("hourglass"), "hourglass", fmt::format("must be in (0, 1] (got {})", sc.hourglass),
               "use 0.03-0.1 (default 0.05): smaller lets hourglass modes grow, larger stiffens bending");
    }
    if (dim == 2 && (s.has("hexahedra") || s.has("hourglass")))
      s.fail(s.node(s.has("hexahedra") ? "hexahedra" : "hourglass"), s.has("hexahedra") ? "hexahedra" : "hourglass",
             "applies to 3D meshes only", "remove it from a 2D scene");
  }
  for (const toml::table* t : src.tables("crack")) {
    Section s(*t, "[[crack]]", src.file, {"from", "to", "center", "normal", "size", "radius", "axis"});
    SceneCrack c;
    c.line = s.line();
    const std::vector<std::string> own = dim == 2 ? std::vector<std::string>{"from", "to"}
                                                  : std::vector<std::string>{"center", "normal", "size", "radius", "axis"};
    for (const auto& [key, value] : *t)
      if (std::find(own.begin(), own.end(), key.str()) == own.end())
        s.fail(&value, key.str(), fmt::format("is a key of {}D cracks", dim == 2 ? 3 : 2),
               dim == 2 ? "a 2D crack is a segment: give from = [x, y] and to = [x, y]"
                        : "a 3D crack is a plane: give center, normal and size = [length, width] (a rectangle) or "
                          "radius (a disc)");
    if (dim == 2) {
      const auto from = s.vector("from", dim), to = s.vector("to", dim);
      if (!from || !to) throw InputError(s.where(), "[[crack]] needs 'from' and 'to'", "give the crack's end points");
      c.from = *from;
      c.to = *to;
    } else {
      const auto center = s.vector("center", 3), normal = s.vector("normal", 3);
      if (!center || !normal)
        throw InputError(s.where(), "[[crack]] needs 'center' and 'normal'", "give the crack's centre and its plane's normal");
      c.center = *center;
      c.normal = *normal;
      if (!(std::hypot(c.normal[0], c.normal[1], c.normal[2]) > 0))
        s.fail(s.node("normal"), "normal", "must be a non-zero vector", "give the normal of the crack's plane");
      if (s.has("size") == s.has("radius"))
        throw InputError(s.where(), "[[crack]] needs one of 'size' (a rectangle) and 'radius' (a disc)",
                         "give size = [length, width] or radius = R, in m");
      if (s.has("radius")) {
        c.radius = s.positive("radius", "give the disc's radius in m");
        if (s.has("axis")) s.fail(s.node("axis"), "axis", "applies to rectangles only", "remove it from a disc");
      } else {
        const toml::array* a = s.node("size")->as_array();
        const std::string fix = "write size = [length, width] in m (length along 'axis')";
        if (!a || a->size() != 2) s.fail(s.node("size"), "size", "must be an array of 2 numbers", fix);
        for (std::size_t k = 0; k < 2; ++k) {
          const toml::node& e = *a->get(k);
          const Real v = e.is_integer() ? Real(*e.value<std::int64_t>()) : e.is_floating_point() ? *e.value<double>() : Real(-1);
          if (!(v > 0) || !std::isfinite(v)) s.fail(s.node("size"), "size", "must hold two positive finite numbers", fix);
          c.size[k] = v;
        }
        if (const auto axis = s.vector("axis", 3)) {
          c.axis = *axis;
          const Real na = std::hypot(c.axis[0], c.axis[1], c.axis[2]), nn = std::hypot(c.normal[0], c.normal[1], c.normal[2]);
          const Real along = std::abs(c.axis[0] * c.normal[0] + c.axis[1] * c.normal[1] + c.axis[2] * c.normal[2]);
          if (!(na > 0) || along > (1 - 1e-6) * na * nn)
            s.fail(s.node("axis"), "axis", "must be a non-zero vector not along the normal",
                   "give the direction of the rectangle's first side, in the crack's plane");
        }
      }
    }
    sc.cracks.push_back(c);
  }
}

namespace {

/// The material models a scene may name: each declares its keys (core/parameters.hpp).
template <class F>
void for_each_model(F&& f) {
  f(static_cast<LinearElastic*>(nullptr));
  f(static_cast<MohrCoulombSoftening*>(nullptr));
}

/// Reads the keys of the model named `model` into `p` (LinearElastic's into its elastic members).
void read_model_parameters(Section& s, const std::string& model, MohrCoulombSoftening::Parameters& p) {
  if (model == MohrCoulombSoftening::scene_model) return read_parameters<MohrCoulombSoftening>(s, p);
  LinearElastic::Parameters e;
  read_parameters<LinearElastic>(s, e);
  p.density = e.density;
  p.young_modulus = e.young_modulus;
  p.poisson_ratio = e.poisson_ratio;
}

int axis_of(const std::string& s) { return s == "x" ? 0 : (s == "y" ? 1 : (s == "z" ? 2 : -1)); }

}  // namespace

void read_materials(const SceneSource& src, Scene& sc) {
  // the table knows every model's keys, so that one of another model is named as such
  std::vector<std::string> keys{"group", "model", "gravity"}, models;
  std::vector<std::pair<std::string, std::vector<std::string>>> keys_of_model;
  for_each_model([&]<class M>(M*) {
    models.emplace_back(M::scene_model);
    keys_of_model.emplace_back(M::scene_model, parameter_names<M>());
    for (const auto& k : keys_of_model.back().second)
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  });
  for (const toml::table* t : src.tables("material")) {
    Section s(*t, "[[material]]", src.file, keys);
    SceneMaterial m;
    m.line = s.line_of("group");
    m.group = s.required_string("group", "name the physical group of elements this material fills");
    m.model = s.choice("model", std::string(LinearElastic::scene_model), models);
    m.gravity = s.boolean("gravity").value_or(true);
    const auto& ours = std::find_if(keys_of_model.begin(), keys_of_model.end(), [&](const auto& e) { return e.first == m.model; })->second;
    for (const auto& [model, their_keys] : keys_of_model)  // a key that only another model takes
      for (const auto& k : their_keys)
        if (s.has(k) && std::find(ours.begin(), ours.end(), k) == ours.end())
          s.fail(s.node(k), k, fmt::format("belongs to model = \"{}\"", model), "remove it, or set that model");
    read_model_parameters(s, m.model, m.parameters);
    if (s.has("strength_seed") && m.parameters.strength_weibull_modulus == 0)
      s.fail(s.node("strength_seed"), "strength_seed", "draws nothing without strength_weibull_modulus",
             "give strength_weibull_modulus (e.g. 4), or remove the seed");
    for (const auto& other : sc.materials)
      if (other.group == m.group)
        throw InputError(fmt::format("{}:{}", src.file.string(), m.line),
                         fmt::format("[[material]] group '{}' is given a material a second time (the first at line {})",
                                     m.group, other.line),
                         "give each group one [[material]]: remove or merge one of the two tables");
    sc.materials.push_back(m);
  }
}

void read_boundaries(const SceneSource& src, Scene& sc) {
  const int dim = sc.dimension;
  for (const toml::table* t : src.tables("boundary")) {
    Section s(*t, "[[boundary]]", src.file, {"group", "fix", "velocity", "ramp_time", "traction", "pressure"});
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
      Section vs(*v, "[[boundary]] velocity", src.file, dim == 2 ? std::vector<std::string>{"x", "y"} : std::vector<std::string>{"x", "y", "z"});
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
}

// (femdem's addition)
void read_initial_stresses(const SceneSource& src, Scene& sc) {
  const int dim = sc.dimension;
  for (const toml::table* t : src.tables("initial_stress")) {
    Section s(*t, "[[initial_stress]]", src.file, {"group", "stress"});
    SceneInitialStress is;
    is.line = s.line_of("group");
    is.group = s.required_string("group", "name the element group");
    const toml::table* st = s.table("stress");
    if (!st) throw InputError(s.where(), "[[initial_stress]] lacks 'stress'", "write stress = { xx = -1e6, yy = -2e6 }");
    const std::vector<std::string> comps = dim == 2 ? std::vector<std::string>{"xx", "yy", "zz", "xy"}
                                                    : std::vector<std::string>{"xx", "yy", "zz", "xy", "yz", "xz"};
    Section ss(*st, "[[initial_stress]] stress", src.file, comps);
    for (std::size_t k = 0; k < comps.size(); ++k) is.stress[k] = ss.number(comps[k], 0);
    sc.initial_stresses.push_back(is);
  }
}

}  // namespace femdem::io::scene_reader
