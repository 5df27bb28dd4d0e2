// The scene's run tables: [damping], [time], [output], [[probe]], [checks] (scene_table.hpp).
#include "scene_table.hpp"

namespace femdem::io::scene_reader {

void read_damping(const SceneSource& src, Scene& sc) {
  if (const toml::table* t = src.top.table("damping")) {
    Section s(*t, "[damping]", src.file, {"type", "alpha", "ratio", "frequency", "particles"});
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
}

void read_time(const SceneSource& src, Scene& sc) {
  {
    const toml::table* t = src.top.table("time");
    if (!t) throw InputError(src.file.string(), "the scene has no [time] section", "add [time] with end_time = ... or steps = ...");
    Section s(*t, "[time]", src.file, {"end_time", "steps", "dt", "safety"});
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
}

void read_output(const SceneSource& src, Scene& sc) {
  sc.output_directory = sc.directory / "out";
  if (const toml::table* t = src.top.table("output")) {
    Section s(*t, "[output]", src.file, {"directory", "vtk_interval", "vtk_pieces", "history_interval", "checkpoint_interval",
                                                  "checkpoint_keep"});
    if (const auto d = s.string("directory")) sc.output_directory = src.absolute(sc.directory, *d);
    sc.vtk_interval = s.non_negative("vtk_interval", 0, "give the interval in s of simulated time (0: the last state only)");
    sc.vtk_pieces = s.boolean("vtk_pieces").value_or(false);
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
}

void read_probes(const SceneSource& src, Scene& sc) {
  for (const toml::table* t : src.tables("probe")) {
    Section s(*t, "[[probe]]", src.file, {"name", "group", "quantity"});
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
}

// (femdem's addition)
void read_checks(const SceneSource& src, Scene& sc) {
  if (const toml::table* t = src.top.table("checks")) {
    Section s(*t, "[checks]", src.file, {"energy_tolerance", "energy_interval", "time_step_interval", "enforce_stable_step"});
    sc.energy_tolerance = s.number("energy_tolerance", 0.1);
    if (!(sc.energy_tolerance > 0)) s.fail(s.node("energy_tolerance"), "energy_tolerance", "must be positive", "e.g. 0.1");
    sc.energy_interval = s.integer("energy_interval").value_or(100);
    sc.time_step_interval = s.integer("time_step_interval").value_or(1000);
    if (sc.energy_interval < 1 || sc.time_step_interval < 1)
      throw InputError(s.where(), "[checks] intervals must be at least 1 step", "e.g. 100");
    sc.enforce_stable_step = s.boolean("enforce_stable_step").value_or(true);
  }
}

// (femdem's addition) how ranks share the work; no effect on one process, nor on any result's bits
void read_parallel(const SceneSource& src, Scene& sc) {
  if (const toml::table* t = src.top.table("parallel")) {
    Section s(*t, "[parallel]", src.file, {"balance_interval", "balance_tolerance"});
    sc.balance_interval = s.integer("balance_interval").value_or(sc.balance_interval);
    if (sc.balance_interval < 0)
      s.fail(s.node("balance_interval"), "balance_interval", "must be 0 (no balance) or a number of steps",
             "e.g. 2000");
    sc.balance_tolerance = s.number("balance_tolerance", sc.balance_tolerance);
    if (!(sc.balance_tolerance >= 0))
      s.fail(s.node("balance_tolerance"), "balance_tolerance", "must be a non-negative fraction", "e.g. 0.05");
  }
}

}  // namespace femdem::io::scene_reader
