#pragma once
/// \file core/error.hpp
/// Every failure femdem reports is a femdem::Error that says where (file and line, key or
/// entity), what is wrong, and the likely fix.
#include <stdexcept>
#include <string>
#include <utility>

namespace femdem {

class Error : public std::runtime_error {
 public:
  /// \param where  file:line, scene key or entity ("element 12 (Gmsh tag 40)")
  /// \param what   what is wrong, as a sentence without the final period
  /// \param fix    the likely cure; empty when there is nothing to suggest
  Error(std::string where, std::string what, std::string fix = {})
      : std::runtime_error(compose(where, what, fix)),
        where_(std::move(where)),
        what_(std::move(what)),
        fix_(std::move(fix)) {}

  [[nodiscard]] const std::string& where() const noexcept { return where_; }
  [[nodiscard]] const std::string& problem() const noexcept { return what_; }
  [[nodiscard]] const std::string& fix() const noexcept { return fix_; }

 private:
  static std::string compose(const std::string& where, const std::string& what,
                             const std::string& fix) {
    std::string s = where.empty() ? what : where + ": " + what;
    if (!fix.empty()) s += ". Fix: " + fix;
    return s;
  }
  std::string where_, what_, fix_;
};

/// The input (mesh, scene, particle file, API call) is wrong; nothing was computed. Exit status 1.
class InputError : public Error {
 public:
  using Error::Error;
};

/// An output file could not be written after the run started (disk full, permissions, a path
/// that became unwritable). Exit status 3.
class OutputError : public Error {
 public:
  using Error::Error;
};

/// The run was stopped because a numerical check failed (unstable step, NaN, energy balance,
/// inverted element). Outputs written so far stay valid. Exit status 2.
class NumericalError : public Error {
 public:
  using Error::Error;
};

}  // namespace femdem
