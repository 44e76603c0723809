// FrameSource: the selected (run, frame) ids and boxes, without loading frames.
#include <catch2/catch.hpp>
#include <stdexcept>
#include <string>

#include "grancorr/analyze/frames/frame_source.hpp"

using namespace grancorr::analyze;

TEST_CASE("FrameSource exposes the selected (run, frame) ids and boxes, equal to the loaded frames'",
          "[frame_source]") {
  const std::string a = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/dense_nu0.80_e0.5_mu0.h5";
  const std::string b = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/transition_nu0.70_e0.5_mu0.h5";
  FrameSource src({a, b}, FrameSelection::parse("3:50:7"), FrameNeeds{});
  // 3, 10, ..., 45 in each run: 7 frames per run, run 0 first.
  REQUIRE(src.size() == 14);
  for (std::size_t k = 0; k < src.size(); ++k) {
    const auto id = src.id(k);
    CHECK(id.run == k / 7);
    CHECK(id.index == static_cast<std::int64_t>(3 + 7 * (k % 7)));
    const auto box = src.box(k);
    const Frame f = src.load(k);
    CHECK(f.run == id.run);
    CHECK(f.index == id.index);
    CHECK(box.Lx == f.box.Lx);
    CHECK(box.Ly == f.box.Ly);
    CHECK(box.offset == f.box.offset);
  }
  // The offset changes from frame to frame (sheared runs): the boxes are per frame, not per run.
  CHECK(src.box(0).offset != src.box(1).offset);
  CHECK_THROWS_AS(src.id(14), std::out_of_range);
  CHECK_THROWS_AS(src.box(14), std::out_of_range);
}
