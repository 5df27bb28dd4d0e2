// The scene's particle tables: [[particles]], [[wall]], [contact], [conversion] (scene_table.hpp).
#include "scene_table.hpp"

#include "femdem/contact/laws/linear_spring_mohr_coulomb.hpp"
#include "femdem/material/elastic_parameters.hpp"

namespace femdem::io::scene_reader {

void read_particles(const SceneSource& src, Scene& sc) {
  const int dim = sc.dimension;
  for (const toml::table* t : src.tables("particles")) {
    Section s(*t, "[[particles]]", src.file, {"file", "generate", "density"});
    SceneParticles p;
    p.line = s.line();
    p.density = s.required_in("density", solid_density, "give the particles' density in kg/m^3");
    const auto f = s.string("file");
    const toml::table* g = s.table("generate");
    if (f.has_value() == (g != nullptr))
      throw InputError(s.where(), "[[particles]] needs exactly one of 'file' and 'generate'",
                       "give a CSV file (file = \"particles.csv\") or a generator table");
    if (f) p.file = src.absolute(sc.directory, *f);
    if (g) {
      Section gs(*g, "[[particles]] generate", src.file, {"box_min", "box_max", "radius_min", "radius_max", "count", "seed"});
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
}

void read_walls(const SceneSource& src, Scene& sc) {
  const int dim = sc.dimension;
  for (const toml::table* t : src.tables("wall")) {
    Section s(*t, "[[wall]]", src.file, {"point", "normal"});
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
}

void read_contact(const SceneSource& src, Scene& sc) {
  using Law = contact::LinearSpringMohrCoulomb<2>;  // (the parameters of both dimensions' law)
  const toml::table* t = src.top.table("contact");
  if (!t) return;
  std::vector<std::string> keys = parameter_names<Law>();
  keys.insert(keys.end(), {"skin", "face_contact", "allow_initial_overlap", "steps_per_collision"});
  Section s(*t, "[contact]", src.file, keys);
  SceneContact c;
  c.line = s.line();
  read_parameters<Law>(s, c.law);
  c.allow_initial_overlap = s.boolean("allow_initial_overlap").value_or(false);
  if (s.has("steps_per_collision"))
    c.steps_per_collision =
        s.non_negative("steps_per_collision", -1, "give the steps per contact duration (0: the stable step only)");
  c.skin = s.non_negative("skin", 0, "give the broad phase's Verlet margin in m (0: a quarter of the mean radius)");
  c.face_contact = s.boolean("face_contact");
  sc.contact = c;
}

void read_conversion(const SceneSource& src, Scene& sc) {
  if (const toml::table* t = src.top.table("conversion")) {
    Section s(*t, "[conversion]", src.file, {"rule", "release_time"});
    sc.conversion_rule = s.choice("rule", "none", {"none", "delete", "inscribed-particle", "particle-cluster"});
    // (kept with rule = "none", where nothing converts: switching the rule is a one-line change)
    sc.release_time = s.non_negative("release_time", 0, "give seconds (0: a converted element's forces vanish at once)");
  }
}

}  // namespace femdem::io::scene_reader
