#include "femdem/io/gmsh.hpp"

#include "femdem/io/input_file.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

extern char** environ;

namespace femdem::io {

namespace {

const char* regenerate = "the file is truncated or was edited by hand: regenerate it with gmsh";

/// Whitespace-separated tokens with line numbers.
class Reader {
 public:
  Reader(std::string_view text, std::string source) : text_(text), source_(std::move(source)) {}

  bool at_end() {
    skip();
    return pos_ >= text_.size();
  }
  int line() const { return token_line_; }

  std::string_view token(std::string_view what) {
    skip();
    if (pos_ >= text_.size())
      fail(fmt::format("unexpected end of file while reading {}", what), regenerate);
    token_line_ = line_;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    return text_.substr(start, pos_ - start);
  }

  long integer(std::string_view what) {
    const auto t = token(what);
    long v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size())
      fail(fmt::format("expected an integer ({}), found '{}'", what, t), regenerate);
    return v;
  }

  /// A declared number of entries: not negative, and not more than the bytes left could hold
  /// (each entry takes at least two), so that no reader allocates for a count the file lacks.
  long count(std::string_view what) {
    const long v = integer(what);
    if (v < 0) fail(fmt::format("{} is negative ({})", what, v), regenerate);
    const std::size_t left = text_.size() - pos_;
    if (std::size_t(v) > left / 2 + 1)
      fail(fmt::format("{} is {}, more than the {} bytes left in the file could hold", what, v, left),
           "the file is cut short or damaged: " + std::string(regenerate));
    return v;
  }

  double real(std::string_view what) {
    const auto t = token(what);
    double v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size())
      fail(fmt::format("expected a number ({}), found '{}'", what, t), regenerate);
    return v;
  }

  /// The rest of the current line (after the last token), trimmed.
  std::string rest_of_line() {
    std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    std::string s(text_.substr(start, pos_ - start));
    const auto b = s.find_first_not_of(" \t\r");
    const auto e = s.find_last_not_of(" \t\r");
    return b == std::string::npos ? std::string{} : s.substr(b, e - b + 1);
  }

  /// The tag of entry i of `declared` entries a section or block announced; a section end
  /// ($...) in its place means the counts are wrong.
  long tag(std::string_view what, long i, long declared, std::string_view container) {
    const std::string_view t = token(what);
    if (!t.empty() && t[0] == '$')
      fail(fmt::format("{} declares {} {}s but ends after {}", container, declared, what, i), regenerate);
    long v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size()) fail(fmt::format("expected a {} tag, found '{}'", what, t), regenerate);
    return v;
  }

  void expect(std::string_view word, std::string_view after) {
    const auto t = token(word);
    if (t != word)
      fail(fmt::format("expected {} after {}, found '{}'", word, after, t),
           "the section's counts do not match its content: " + std::string(regenerate));
  }

  [[noreturn]] void fail(const std::string& what, const std::string& fix) const {
    throw InputError(fmt::format("{}:{}", source_, token_line_), what, fix);
  }

  /// Skips to the line after `$End<name>`.
  void skip_section(std::string_view name) {
    const std::string end = "$End" + std::string(name.substr(1));
    while (true) {
      const auto t = token(fmt::format("the end of section {} ({})", name, end));
      if (t == end) return;
    }
  }

 private:
  void skip() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  std::string_view text_;
  std::string source_;
  std::size_t pos_ = 0;
  int line_ = 1, token_line_ = 1;
};

std::string element_type_name(int t) {
  switch (t) {
    case 1: return "2-node line";
    case 2: return "3-node triangle";
    case 3: return "4-node quadrangle";
    case 4: return "4-node tetrahedron";
    case 5: return "8-node hexahedron";
    case 6: return "6-node prism";
    case 7: return "5-node pyramid";
    case 8: return "3-node second-order line";
    case 9: return "6-node second-order triangle";
    case 10: return "9-node second-order quadrangle";
    case 11: return "10-node second-order tetrahedron";
    case 12: return "27-node second-order hexahedron";
    case 15: return "1-node point";
    case 16: return "8-node second-order quadrangle";
    case 17: return "20-node second-order hexahedron";
    default: return "unknown";
  }
}

struct RawElement {
  int type;
  long tag;
  int entity_dim;
  std::vector<long> nodes;
  std::vector<int> physical;
  int line;
};

template <int Dim>
class GmshParser {
 public:
  GmshParser(std::string_view text, const std::string& source) : in_(text, source), source_(source) {
    builder_.set_source(source);
  }

  Mesh<Dim> parse(bool spatial_order) {
    bool have_format = false, have_nodes = false, have_elements = false;
    while (!in_.at_end()) {
      const std::string section(in_.token("a section header"));
      if (section == "$MeshFormat") {
        read_format();
        have_format = true;
      } else if (!have_format) {
        in_.fail(fmt::format("the file does not start with $MeshFormat (found '{}')", section),
                 "give a Gmsh .msh file (format 4.1 or 2.2, ASCII)");
      } else if (section == "$PhysicalNames") {
        read_physical_names();
      } else if (section == "$Entities") {
        read_entities();
      } else if (section == "$Nodes") {
        version_ >= 4 ? read_nodes_v4() : read_nodes_v2();
        have_nodes = true;
      } else if (section == "$Elements") {
        version_ >= 4 ? read_elements_v4() : read_elements_v2();
        have_elements = true;
      } else if (!section.empty() && section[0] == '$') {
        in_.skip_section(section);
      } else {
        in_.fail(fmt::format("expected a section header such as $Nodes, found '{}'", section), regenerate);
      }
    }
    if (!have_format) in_.fail("the file is empty", "give a Gmsh .msh file (format 4.1 or 2.2, ASCII)");
    if (!have_nodes) in_.fail("the file has no $Nodes section", regenerate);
    if (!have_elements) in_.fail("the file has no $Elements section", regenerate);
    add_elements();
    return builder_.build(spatial_order);
  }

 private:
  void read_format() {
    version_ = in_.real("the format version");
    const long file_type = in_.integer("the file type");
    in_.integer("the data size");
    if (!(version_ == 2.2 || (version_ >= 4.1 && version_ < 5)))
      in_.fail(fmt::format("unsupported .msh format version {}", version_),
               "save the mesh as version 4.1 or 2.2 (gmsh -format msh41, or Mesh.MshFileVersion = 4.1)");
    if (file_type != 0)
      in_.fail("the .msh file is binary", "save it as ASCII (Mesh.Binary = 0, or gmsh without -bin)");
    in_.expect("$EndMeshFormat", "the format line");
  }

  void read_physical_names() {
    const long n = in_.count("the number of physical names");
    for (long i = 0; i < n; ++i) {
      const int dim = int(in_.integer("a physical group's dimension"));
      const int tag = int(in_.integer("a physical group's tag"));
      std::string name = in_.rest_of_line();
      if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
      if (name.empty()) in_.fail("a physical group has an empty name", "name every physical group in the .geo");
      names_[{dim, tag}] = name;
    }
    in_.expect("$EndPhysicalNames", "the physical names");
  }

  void read_entities() {
    long counts[4];
    for (long& c : counts) c = in_.count("an entity count");
    for (int dim = 0; dim < 4; ++dim)
      for (long i = 0; i < counts[dim]; ++i) {
        const int tag = int(in_.integer("an entity tag"));
        for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) in_.real("an entity's bounding box");
        const long nphys = in_.count("the number of physical tags");
        auto& list = entity_physical_[{dim, tag}];
        for (long p = 0; p < nphys; ++p) list.push_back(int(in_.integer("a physical tag")));
        if (dim > 0) {
          const long nb = in_.count("the number of bounding entities");
          for (long b = 0; b < nb; ++b) in_.integer("a bounding entity");
        }
      }
    in_.expect("$EndEntities", "the entities");
  }

  void add_node(long tag, double x, double y, double z) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
      in_.fail(fmt::format("node tag {} has a non-finite coordinate ({}, {}, {})", tag, x, y, z),
               "every coordinate must be a finite number: repair the geometry and remesh");
    if (Dim == 2 && std::abs(z) > 1e-9 * (1 + std::abs(x) + std::abs(y)))
      in_.fail(fmt::format("node tag {} has z = {}, but a 2D model lies in the z = 0 plane", tag, z),
               "build the 2D geometry in the xy-plane, or set dimension = 3");
    if (node_index_.count(tag))
      in_.fail(fmt::format("node tag {} is defined twice", tag), regenerate);
    Vec<Dim> X;
    X[0] = x;
    X[1] = y;
    if constexpr (Dim == 3) X[2] = z;
    node_index_[tag] = builder_.add_node(X, tag).value;
  }

  void read_nodes_v2() {
    const long n = in_.count("the number of nodes");
    for (long i = 0; i < n; ++i) {
      const long tag = in_.tag("node", i, n, "$Nodes");
      const double x = in_.real("a coordinate"), y = in_.real("a coordinate"), z = in_.real("a coordinate");
      add_node(tag, x, y, z);
    }
    in_.expect("$EndNodes", fmt::format("the {} nodes $Nodes declares", n));
  }

  void read_nodes_v4() {
    const long blocks = in_.count("the number of node blocks");
    const long total = in_.count("the number of nodes");
    in_.integer("the smallest node tag");
    in_.integer("the largest node tag");
    long seen = 0;
    for (long b = 0; b < blocks; ++b) {
      in_.integer("a block's entity dimension");
      in_.integer("a block's entity tag");
      const long parametric = in_.integer("a block's parametric flag");
      const long n = in_.count("the number of nodes in a block");
      std::vector<long> tags(static_cast<std::size_t>(n), 0L);
      for (long i = 0; i < n; ++i) tags[std::size_t(i)] = in_.tag("node", i, n, "a node block");
      for (long i = 0; i < n; ++i) {
        const double x = in_.real("a coordinate"), y = in_.real("a coordinate"), z = in_.real("a coordinate");
        for (long p = 0; p < parametric; ++p) in_.real("a parametric coordinate");
        add_node(tags[std::size_t(i)], x, y, z);
      }
      seen += n;
    }
    if (seen != total)
      in_.fail(fmt::format("$Nodes declares {} nodes but its blocks hold {}", total, seen), regenerate);
    in_.expect("$EndNodes", fmt::format("the {} nodes $Nodes declares", total));
  }

  int nodes_of_type(int type) {
    const int n = gmsh_type_nodes(type);
    if (n == 0)
      in_.fail(fmt::format("element type {} ({}) is not supported", type, element_type_name(type)),
               Dim == 2 ? "femdem uses linear 3-node triangles and 4-node quadrangles: set Mesh.ElementOrder = 1"
                        : "femdem uses linear 4-node tetrahedra and 8-node hexahedra: set Mesh.ElementOrder = 1");
    return n;
  }

  void read_elements_v2() {
    const long n = in_.count("the number of elements");
    for (long i = 0; i < n; ++i) {
      RawElement e;
      e.tag = in_.tag("element", i, n, "$Elements");
      e.line = in_.line();
      e.type = int(in_.integer("an element type"));
      const int nn = nodes_of_type(e.type);
      e.entity_dim = gmsh_type_dimension(e.type);
      const long ntags = in_.count("the number of element tags");
      long physical = 0;
      for (long k = 0; k < ntags; ++k) {
        const long v = in_.integer("an element tag");
        if (k == 0) physical = v;
      }
      if (physical != 0) e.physical.push_back(int(physical));
      for (int a = 0; a < nn; ++a) e.nodes.push_back(in_.integer("an element's node tag"));
      raw_.push_back(std::move(e));
    }
    in_.expect("$EndElements", fmt::format("the {} elements $Elements declares", n));
  }

  void read_elements_v4() {
    const long blocks = in_.count("the number of element blocks");
    const long total = in_.count("the number of elements");
    in_.integer("the smallest element tag");
    in_.integer("the largest element tag");
    long seen = 0;
    for (long b = 0; b < blocks; ++b) {
      const int dim = int(in_.integer("a block's entity dimension"));
      const int entity = int(in_.integer("a block's entity tag"));
      const int type = int(in_.integer("a block's element type"));
      const long n = in_.count("the number of elements in a block");
      const int nn = nodes_of_type(type);
      const auto phys = entity_physical_.find({dim, entity});
      for (long i = 0; i < n; ++i) {
        RawElement e;
        e.tag = in_.tag("element", i, n, "an element block");
        e.line = in_.line();
        e.type = type;
        e.entity_dim = dim;
        if (phys != entity_physical_.end()) e.physical = phys->second;
        for (int a = 0; a < nn; ++a) e.nodes.push_back(in_.integer("an element's node tag"));
        raw_.push_back(std::move(e));
      }
      seen += n;
    }
    if (seen != total)
      in_.fail(fmt::format("$Elements declares {} elements but its blocks hold {}", total, seen), regenerate);
    in_.expect("$EndElements", fmt::format("the {} elements $Elements declares", total));
  }

  std::string group_name(int dim, int tag) const {
    const auto it = names_.find({dim, tag});
    return it != names_.end() ? it->second : std::to_string(tag);
  }

  void add_elements() {
    for (const auto& [key, name] : names_) builder_.declare_group(name);
    for (const RawElement& e : raw_) {
      const std::string where = fmt::format("{}:{}", source_, e.line);
      std::vector<Index> nodes;
      for (long t : e.nodes) {
        const auto it = node_index_.find(t);
        if (it == node_index_.end())
          throw InputError(where, fmt::format("element tag {} references node tag {}, which $Nodes does not define", e.tag, t),
                           regenerate);
        nodes.push_back(it->second);
      }
      const int edim = gmsh_type_dimension(e.type);
      if (edim > Dim)
        throw InputError(where, fmt::format("element tag {} is a {} ({}D) in a {}D model", e.tag, element_type_name(e.type), edim, Dim),
                         fmt::format("set [model] dimension = {} or mesh the geometry in {}D", edim, Dim));
      if (edim == Dim) {
        const ElementId id = builder_.add_element_nodes(e.type, nodes, e.tag);
        for (int p : e.physical) builder_.add_to_group(group_name(edim, p), id);
      } else if (edim == Dim - 1) {
        std::vector<NodeId> f;
        for (Index n : nodes) f.emplace_back(n);
        for (int p : e.physical) builder_.add_facet_to_group(group_name(edim, p), f);
      } else {
        for (int p : e.physical)
          for (Index n : nodes) builder_.add_node_to_group(group_name(edim, p), NodeId(n));
      }
    }
  }

  Reader in_;
  std::string source_;
  MeshBuilder<Dim> builder_;
  double version_ = 0;
  std::map<std::pair<int, int>, std::string> names_;
  std::map<std::pair<int, int>, std::vector<int>> entity_physical_;
  std::unordered_map<long, Index> node_index_;
  std::vector<RawElement> raw_;
};

}  // namespace

template <int Dim>
Mesh<Dim> parse_gmsh(std::string_view text, const std::string& source, bool spatial_order) {
  return GmshParser<Dim>(text, source).parse(spatial_order);
}

template <int Dim>
Mesh<Dim> read_gmsh(const std::filesystem::path& file, bool spatial_order) {
  return parse_gmsh<Dim>(read_input_file(file, mesh_file), file.string(), spatial_order);
}

void mesh_geo(const std::filesystem::path& geo, const std::filesystem::path& msh, int dim) {
  check_input_file(geo, mesh_file);
  std::error_code ec;
  if (msh.has_parent_path()) std::filesystem::create_directories(msh.parent_path(), ec);
  const std::string log_path = msh.string() + ".log";
  const std::string geo_s = geo.string(), msh_s = msh.string(), dim_s = fmt::format("-{}", dim);
  std::vector<std::string> args{"gmsh", geo_s, dim_s, "-format", "msh41", "-o", msh_s, "-v", "3"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "gmsh", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    throw InputError(geo.string(), "the mesh is a .geo script, which needs the gmsh program, and gmsh was not found",
                     "install it (apt install gmsh) or give a .msh file in [mesh] file");
  int status = 0;
  waitpid(pid, &status, 0);
  std::string log;
  {
    std::ifstream l(log_path);
    std::stringstream ss;
    ss << l.rdbuf();
    log = ss.str();
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !std::filesystem::exists(msh)) {
    std::string tail = log.size() > 1500 ? log.substr(log.size() - 1500) : log;
    throw InputError(geo.string(), "gmsh failed to mesh the script:\n" + tail,
                     "correct the .geo (open it in the gmsh GUI to see the problem)");
  }
}

template Mesh<2> read_gmsh<2>(const std::filesystem::path&, bool);
template Mesh<3> read_gmsh<3>(const std::filesystem::path&, bool);
template Mesh<2> parse_gmsh<2>(std::string_view, const std::string&, bool);
template Mesh<3> parse_gmsh<3>(std::string_view, const std::string&, bool);

}  // namespace femdem::io
