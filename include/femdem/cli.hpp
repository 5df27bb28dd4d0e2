#pragma once
/// \file cli.hpp
/// The `femdem` command: `femdem run SCENE [--out DIR] [--threads N] [--quiet]`,
/// `femdem check SCENE`, `femdem --version`. The exit status is 0 (finished, or nothing left to
/// simulate), 1 (bad input, nothing computed), 2 (a numerical check stopped the run; the outputs
/// so far are valid), 3 (an output could not be written after the run started), 128 + the
/// signal (SIGINT, SIGTERM: interrupted; summary.json says so).
#include <iosfwd>
#include <string>
#include <vector>

namespace femdem::cli {

/// Runs the command with these arguments (without the program name), printing to out/err.
int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace femdem::cli
