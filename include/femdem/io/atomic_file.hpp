#pragma once
/// \file io/atomic_file.hpp
/// Every output file is written whole or not at all: the content goes to a temporary file in
/// the same directory, which is then renamed over the target (atomic on POSIX file systems).
#include <filesystem>
#include <string_view>

namespace femdem::io {

/// Writes content to path atomically; creates missing parent directories. Throws OutputError.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace femdem::io
