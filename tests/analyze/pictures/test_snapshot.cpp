// The snapshot draws what it says: a disc's colour at its centre, a force line where a contact is
// (also across the Lees–Edwards boundary), the requested size and format.
#include <cairo.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "common/temp_dir.hpp"
#include "grancorr/analyze/pictures/snapshot.hpp"

using namespace grancorr;

namespace {
struct Pixel {
  double r, g, b;
};

Pixel pixel_at(const std::string& png, double x, double y) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(png.c_str());
  REQUIRE(cairo_surface_status(s) == CAIRO_STATUS_SUCCESS);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* data = cairo_image_surface_get_data(s);
  const auto* px = reinterpret_cast<const std::uint32_t*>(data + static_cast<int>(y) * stride) + static_cast<int>(x);
  const std::uint32_t v = *px;
  Pixel p{((v >> 16) & 0xff) / 255.0, ((v >> 8) & 0xff) / 255.0, (v & 0xff) / 255.0};
  cairo_surface_destroy(s);
  return p;
}

// Two grains in contact across the right/left (x) boundary, one isolated grain, in a 10×10 cell.
analyze::SnapshotInput scene(double offset) {
  analyze::SnapshotInput in;
  in.box = {10.0, 10.0, offset};
  in.position = {4.6, 0.0, -4.6, 0.0, 0.0, 3.0};
  in.diameter = {1.0, 1.0, 1.4};
  in.force = {-2.0, 0.0, 2.0, 0.0, 0.0, 0.5};
  in.contacts.pair = {0, 1};
  in.contacts.normal = {1.0, 0.0};
  in.contacts.force_normal = {2.0};
  return in;
}
}  // namespace

TEST_CASE("snapshot: disc colour at a known centre, force line at a known contact", "[snapshot]") {
  test::TempDir dir;
  const auto png = dir.file("s.png");
  analyze::SnapshotOptions opt;
  opt.width = 600;
  const auto in = scene(0.0);
  analyze::render_snapshot(in, opt, png);
  const auto g = analyze::snapshot_geometry(in.box, opt);
  // The isolated grain (|F| = 0.5 of the largest 2.0): its centre has the ramp's colour at 0.25.
  // Tolerance 1.5/255 per channel: 8-bit quantisation of the fill colour.
  const auto want = analyze::force_colour(0.25);
  const auto got = pixel_at(png, g.px(0.0, 10.0), g.py(3.0, 10.0));
  CHECK(got.r == Approx(want.r).margin(1.5 / 255));
  CHECK(got.g == Approx(want.g).margin(1.5 / 255));
  CHECK(got.b == Approx(want.b).margin(1.5 / 255));
  // The contact crosses the x boundary: a force line (red) lies on y = 0 just inside both edges,
  // beyond both discs (which end 0.1 before the edges).
  for (double x : {4.95, -4.95}) {
    const auto p = pixel_at(png, g.px(x, 10.0), g.py(0.0, 10.0));
    INFO("x = " << x);
    CHECK(p.r > 0.7);
    CHECK(p.g < 0.3);
    CHECK(p.b < 0.3);
  }
  // Empty space stays white.
  const auto w = pixel_at(png, g.px(0.0, 10.0), g.py(-3.0, 10.0));
  CHECK(w.r == 1.0);
  CHECK(w.g == 1.0);
  CHECK(w.b == 1.0);
  // Requested width; the height follows from the (square) box.
  cairo_surface_t* s = cairo_image_surface_create_from_png(png.c_str());
  CHECK(cairo_image_surface_get_width(s) == 600);
  CHECK(cairo_image_surface_get_height(s) == g.height);
  cairo_surface_destroy(s);
}

TEST_CASE("snapshot: a disc straddling the top edge shows its image shifted by the offset", "[snapshot]") {
  test::TempDir dir;
  const auto png = dir.file("le.png");
  analyze::SnapshotOptions opt;
  opt.width = 600;
  auto in = scene(3.0);
  in.position[5] = 4.7;  // the isolated grain, radius 0.7, pokes 0.2 above the top edge
  analyze::render_snapshot(in, opt, png);
  const auto g = analyze::snapshot_geometry(in.box, opt);
  // Its image below the bottom edge is at (0 − Δ, 4.7 − 10) = (−3, −5.3): reaches up to −4.6.
  const auto want = analyze::force_colour(0.25);
  const auto p = pixel_at(png, g.px(-3.0, 10.0), g.py(-4.9, 10.0));
  CHECK(p.g == Approx(want.g).margin(1.5 / 255));
  // Not at the unshifted place.
  const auto q = pixel_at(png, g.px(0.0, 10.0), g.py(-4.9, 10.0));
  CHECK(q.r == 1.0);
}

TEST_CASE("snapshot: svg and pdf are written; an unknown format leaves no file", "[snapshot]") {
  test::TempDir dir;
  analyze::SnapshotOptions opt;
  for (const char* name : {"s.svg", "s.pdf"}) {
    const auto p = dir.file(name);
    analyze::render_snapshot(scene(0.0), opt, p);
    CHECK(std::filesystem::file_size(p) > 1000);
  }
  CHECK_THROWS_WITH(analyze::render_snapshot(scene(0.0), opt, dir.file("s.bmp")),
                    Catch::Contains("unknown picture format"));
  CHECK_FALSE(std::filesystem::exists(dir.file("s.bmp")));
  CHECK_FALSE(std::filesystem::exists(dir.file("s.bmp.tmp")));
}
