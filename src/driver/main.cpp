#include "femdem/cli.hpp"
#include "femdem/core/communicator.hpp"

#include <iostream>
#include <sstream>

int main(int argc, char** argv) {
  // under mpirun every rank runs the same scene; the first speaks and writes for all of them
  femdem::parallel::start_ranks(argc, argv);
  std::vector<std::string> args(argv + 1, argv + argc);
  std::ostringstream silent;
  const bool first = femdem::parallel::world().rank() == 0;
  const int status = femdem::cli::run(args, first ? std::cout : silent, first ? std::cerr : silent);
  femdem::parallel::stop_ranks();
  return status;
}
