// grancorr-sample-writer FILE [N] [FRAMES]: writes a synthetic trajectory (random positions, forces
// and contacts; not physics) through formats/. Used by tests and by the demo when no simulator run
// is wanted.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "formats/random_run.hpp"
#include "grancorr/formats/trajectory_writer.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: grancorr-sample-writer FILE [N] [FRAMES]\n");
    return 2;
  }
  const int n = argc > 2 ? std::atoi(argv[2]) : 100;
  const int frames = argc > 3 ? std::atoi(argv[3]) : 10;
  try {
    grancorr::test::write_random_run(argv[1], n, frames);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grancorr-sample-writer: %s\n", e.what());
    return 2;
  }
  return 0;
}
