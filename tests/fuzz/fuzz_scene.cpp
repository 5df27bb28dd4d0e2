// libFuzzer entry point: the scene reader (tests/fuzz/targets.hpp). Built and run by tools/fuzz.sh.
#include "targets.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  femdem::fuzz::scene(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
