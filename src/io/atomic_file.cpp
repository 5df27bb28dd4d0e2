#include "femdem/io/atomic_file.hpp"

#include "femdem/core/error.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <system_error>

#include <unistd.h>

namespace femdem::io {

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  if (ec)
    throw OutputError(path.parent_path().string(), "cannot create the output directory: " + ec.message(),
                "check the path and its permissions, or choose another with --out");
  const std::filesystem::path tmp = path.string() + fmt::format(".tmp{}", ::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw OutputError(tmp.string(), fmt::format("cannot open for writing: {}", std::strerror(errno)),
                  "check the directory's permissions and free space");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      throw OutputError(tmp.string(), "writing failed (disk full?)", "free some space and run again");
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(tmp, ec);
    throw OutputError(path.string(), "cannot replace the file: " + why, "check the directory's permissions");
  }
}

}  // namespace femdem::io
