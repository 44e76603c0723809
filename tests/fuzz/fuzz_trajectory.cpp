// libFuzzer target (built with -DGRANCORR_FUZZ=ON; docs/testing.md has the command).
#include <cstddef>
#include <cstdint>

#include "fuzz_entry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return grancorr::fuzz::read_trajectory_bytes(data, size);
}
