#include "femdem/io/particles_csv.hpp"

#include "femdem/core/error.hpp"
#include "femdem/io/input_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace femdem::io {

namespace {
std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string_view::npos ? std::string{} : std::string(s.substr(b, e - b + 1));
}

std::vector<std::string> split(std::string_view line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}
}  // namespace

template <int Dim>
std::vector<ParticleRecord<Dim>> parse_particles_csv(std::string_view text, const std::string& source) {
  const std::vector<std::string> known = Dim == 2 ? std::vector<std::string>{"x", "y", "radius", "vx", "vy"}
                                                  : std::vector<std::string>{"x", "y", "z", "radius", "vx", "vy", "vz"};
  const std::string expected = Dim == 2 ? "x,y,radius[,vx,vy]" : "x,y,z,radius[,vx,vy,vz]";
  std::vector<int> column_of;  // column -> index in known
  std::vector<ParticleRecord<Dim>> out;
  int line_no = 0;
  bool have_header = false;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const auto nl = text.find('\n', pos);
    const std::string_view line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::string where = fmt::format("{}:{}", source, line_no);
    const auto fields = split(t);
    if (!have_header) {
      for (const auto& f : fields) {
        const auto it = std::find(known.begin(), known.end(), f);
        if (it == known.end())
          throw InputError(where, fmt::format("unknown column '{}' in the header row", f),
                           fmt::format("a {}D particle file has the columns {}", Dim, expected));
        column_of.push_back(int(it - known.begin()));
      }
      for (int k = 0; k <= Dim; ++k)
        if (std::find(column_of.begin(), column_of.end(), k) == column_of.end())
          throw InputError(where, fmt::format("the header row lacks the column '{}'", known[std::size_t(k)]),
                           fmt::format("a {}D particle file has the columns {}", Dim, expected));
      int nv = 0;
      for (int c : column_of) nv += c > Dim;
      if (nv != 0 && nv != Dim)
        throw InputError(where, "give all velocity components or none", fmt::format("use the columns {}", expected));
      have_header = true;
      continue;
    }
    if (fields.size() != column_of.size())
      throw InputError(where, fmt::format("the row has {} fields, the header {}", fields.size(), column_of.size()),
                       "give one number per column on every row");
    ParticleRecord<Dim> p;
    for (std::size_t c = 0; c < fields.size(); ++c) {
      double v = 0;
      const auto& f = fields[c];
      const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
      if (f.empty() || r.ec != std::errc() || r.ptr != f.data() + f.size() || !std::isfinite(v))
        throw InputError(where, fmt::format("column '{}' holds '{}', which is not a finite number",
                                            known[std::size_t(column_of[c])], f),
                         "give numbers in SI units (m, m/s)");
      const int k = column_of[c];
      if (k < Dim) p.position[k] = v;
      else if (k == Dim) p.radius = v;
      else p.velocity[k - Dim - 1] = v;
    }
    if (!(p.radius > 0))
      throw InputError(where, fmt::format("the radius must be positive (got {})", p.radius), "give the radius in m");
    out.push_back(p);
  }
  if (!have_header)
    throw InputError(source, "the particle file is empty", fmt::format("give a header row ({}) and one row per particle", expected));
  if (out.empty())
    throw InputError(source, "the particle file has a header row but no particles",
                     "give one row per particle after the header, or remove the [[particles]] table");
  return out;
}

template <int Dim>
std::vector<ParticleRecord<Dim>> read_particles_csv(const std::filesystem::path& file) {
  return parse_particles_csv<Dim>(read_input_file(file, particle_file), file.string());
}

template std::vector<ParticleRecord<2>> read_particles_csv<2>(const std::filesystem::path&);
template std::vector<ParticleRecord<3>> read_particles_csv<3>(const std::filesystem::path&);
template std::vector<ParticleRecord<2>> parse_particles_csv<2>(std::string_view, const std::string&);
template std::vector<ParticleRecord<3>> parse_particles_csv<3>(std::string_view, const std::string&);

}  // namespace femdem::io
