#pragma once
// The scene reader's tools (private to src/io): Section, one TOML table read with file:line
// errors that name the key and reject unknown ones, and read_parameters(), which reads a
// policy's declared keys (core/parameters.hpp) and reports its validate()'s verdict at the
// key's line. One reader per table of the scene uses them (scene_*.cpp).
#include "femdem/core/error.hpp"
#include "femdem/core/parameters.hpp"
#include "femdem/io/scene.hpp"
#include "nearest_name.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace femdem::io::scene_reader {

inline std::string type_name(const toml::node& n) {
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
  /// A required number within a range (core/parameters.hpp), with the range's complaint.
  Real required_in(std::string_view key, const ParameterRange& range, const std::string& fix) {
    const Real v = required_number(key, fix);
    if (!range.contains(v)) fail(node(key), key, range.complaint(v), fix);
    return v;
  }
  Real positive(std::string_view key, const std::string& fix) { return required_in(key, above(0), fix); }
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
      const std::string best = nearest_name(key, known_);
      std::string list;
      for (const auto& c : known_) list += (list.empty() ? "" : ", ") + c;
      const std::string fix = !best.empty() ? fmt::format("did you mean '{}'?", best)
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
inline std::vector<const toml::table*> tables_of(const toml::table& root, std::string_view key, const std::string& file) {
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

/// The keys of a policy's parameters, as Section's list of known keys.
template <DeclaresParameters Policy>
[[nodiscard]] std::vector<std::string> parameter_names() {
  std::vector<std::string> out;
  for (const auto& k : Policy::parameter_keys()) out.emplace_back(k.key);
  return out;
}

/// Reads the keys Policy declares from `s` into `p` (a required key that is missing, a value of
/// the wrong type: at the key's line), then runs Policy::validate(p) and reports a bad value
/// at the line of the key it names.
template <DeclaresParameters Policy>
void read_parameters(Section& s, typename Policy::Parameters& p) {
  using P = typename Policy::Parameters;
  for (const auto& k : Policy::parameter_keys()) {
    const std::string fix(k.fix);
    if (const auto* m = std::get_if<Real P::*>(&k.member)) {
      if (k.need == required) p.**m = s.required_number(k.key, fix);
      else if (const auto v = s.number(k.key)) p.**m = *v;
    } else if (const auto* b = std::get_if<bool P::*>(&k.member)) {
      if (const auto v = s.boolean(k.key)) p.**b = *v;
    } else if (const auto* c = std::get_if<std::uint64_t P::*>(&k.member)) {
      if (const auto v = s.integer(k.key)) {
        if (*v < 0) s.fail(s.node(k.key), k.key, fmt::format("must not be negative (got {})", *v), fix);
        p.**c = std::uint64_t(*v);
      }
    } else if (const auto* t = std::get_if<PiecewiseLinear P::*>(&k.member)) {
      if (auto points = s.table_points(k.key); !points.empty()) p.**t = PiecewiseLinear(std::move(points), std::string(k.key));
    }
  }
  try {
    Policy::validate(p);
  } catch (const ParameterError& e) {
    s.fail(s.node(e.key()), e.key(), e.problem(), e.fix());
  }
}

/// What every table's reader sees: the parsed file, its top-level Section and the scene so far.
struct SceneSource {
  const toml::table& root;
  const std::filesystem::path& file;
  Section& top;
  /// A path of the scene, relative to the scene's directory unless absolute.
  [[nodiscard]] std::filesystem::path absolute(const std::filesystem::path& directory, const std::string& p) const {
    const std::filesystem::path q(p);
    return q.is_absolute() ? q : directory / q;
  }
  [[nodiscard]] std::vector<const toml::table*> tables(std::string_view key) const { return tables_of(root, key, file.string()); }
};

// One reader per table, in the order parse_scene calls them (a later one may read what an
// earlier one set: the dimension, the materials' groups, the conversion rule).
void read_model(const SceneSource& src, Scene& sc);            // [model]
void read_mesh(const SceneSource& src, Scene& sc);             // [mesh], [[crack]]
void read_materials(const SceneSource& src, Scene& sc);        // [[material]]
void read_boundaries(const SceneSource& src, Scene& sc);       // [[boundary]]
void read_initial_stresses(const SceneSource& src, Scene& sc); // [[initial_stress]]
void read_particles(const SceneSource& src, Scene& sc);        // [[particles]]
void read_walls(const SceneSource& src, Scene& sc);            // [[wall]]
void read_contact(const SceneSource& src, Scene& sc);          // [contact]
void read_conversion(const SceneSource& src, Scene& sc);       // [conversion]
void read_damping(const SceneSource& src, Scene& sc);          // [damping]
void read_time(const SceneSource& src, Scene& sc);             // [time]
void read_output(const SceneSource& src, Scene& sc);           // [output]
void read_probes(const SceneSource& src, Scene& sc);           // [[probe]]
void read_checks(const SceneSource& src, Scene& sc);           // [checks]
void read_parallel(const SceneSource& src, Scene& sc);         // [parallel]

}  // namespace femdem::io::scene_reader
