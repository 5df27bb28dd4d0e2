#include "femdem/io/input_file.hpp"

#include "femdem/core/error.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace femdem::io {

namespace {
std::string size_text(std::uintmax_t bytes) {
  if (bytes >= (std::uintmax_t(1) << 30)) return fmt::format("{:.1f} GiB", double(bytes) / double(std::uintmax_t(1) << 30));
  return fmt::format("{:.1f} MiB", double(bytes) / double(std::uintmax_t(1) << 20));
}
}  // namespace

void check_input_file(const std::filesystem::path& file, const InputKind& kind) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (file.empty()) throw InputError(kind.name, "the path is empty", "give the file's path");
  if (ec || st.type() == fs::file_type::not_found)
    throw InputError(file.string(), fmt::format("cannot open the {}: it does not exist", kind.name),
                     "check the path (relative paths are relative to the scene file)");
  if (st.type() == fs::file_type::directory)
    throw InputError(file.string(), fmt::format("is a directory, not a {}", kind.name), "give the file inside it");
  if (st.type() != fs::file_type::regular)
    throw InputError(file.string(), fmt::format("is not a regular file (a device, pipe or socket), so it cannot be a {}", kind.name),
                     "give a file on disk");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (!ec && size > kind.max_bytes)
    throw InputError(file.string(), fmt::format("the {} is {}, above the limit of {}", kind.name, size_text(size), size_text(kind.max_bytes)),
                     "check that it is the right file");
}

std::string read_input_file(const std::filesystem::path& file, const InputKind& kind) {
  check_input_file(file, kind);
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw InputError(file.string(), fmt::format("cannot open the {}: {}", kind.name, std::strerror(errno)),
                     "check the path and its permissions");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(file.string(), fmt::format("reading the {} failed", kind.name), "check the file system");
  return ss.str();
}

}  // namespace femdem::io
