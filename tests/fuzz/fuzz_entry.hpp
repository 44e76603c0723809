#pragma once
// The one entry of the trajectory-reader fuzzer, shared by the libFuzzer target and the corpus
// replay that ctest runs: the same bytes take the same path in both.
#include <cstddef>
#include <cstdint>

namespace grancorr::fuzz {

// Opens `data` as a trajectory file and reads everything the reader offers. A FormatError is
// the expected answer to a bad file; anything else (another exception, a crash, a sanitizer
// report, a huge allocation) is a finding. Returns 0.
int read_trajectory_bytes(const std::uint8_t* data, std::size_t size);

}  // namespace grancorr::fuzz
