#pragma once
// Snapshot of one frame's force network, drawn with cairo: grains as discs in the simulation cell
// coloured by the magnitude of their total force (with a colour bar), contact-force lines between
// centres with width proportional to the normal force, drawn through the Lees–Edwards boundary
// (each contact as the two half-segments from each centre towards the other's nearest image,
// clipped to the cell), discs that straddle an edge drawn with their periodic images, and the
// shear direction indicated by arrows along the top (+x) and bottom (−x) edges.
#include <string>
#include <vector>

#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/formats/trajectory.hpp"

namespace grancorr::analyze {

struct SnapshotInput {
  formats::LeesEdwardsBox box;
  std::vector<double> position;     // 2N, wrapped into the cell
  std::vector<double> diameter;     // N
  std::vector<double> force;        // 2N total force per grain; empty: discs drawn uncoloured
  formats::FrameContacts contacts;  // pair, normal, force_normal are used
};

struct SnapshotOptions {
  int width = 1000;  // pixels (PNG) or points (SVG/PDF); the height follows from the box aspect
  std::string title;
};

// Where a point of the cell lands in the picture (pixels from the top-left corner).
struct SnapshotGeometry {
  double scale = 1.0;   // pixels per length unit
  double origin_x = 0;  // pixel of x = −Lx/2
  double origin_y = 0;  // pixel of y = +Ly/2 (top edge)
  int width = 0;
  int height = 0;
  [[nodiscard]] double px(double x, double Lx) const { return origin_x + (x + 0.5 * Lx) * scale; }
  [[nodiscard]] double py(double y, double Ly) const { return origin_y + (0.5 * Ly - y) * scale; }
};

[[nodiscard]] SnapshotGeometry snapshot_geometry(const formats::LeesEdwardsBox& box, const SnapshotOptions& options);

// The colour (r, g, b in [0, 1]) of a force magnitude relative to the largest: a perceptually
// uniform blue–green–yellow ramp (viridis anchors).
struct Rgb {
  double r, g, b;
};
[[nodiscard]] Rgb force_colour(double fraction);

// Writes the picture to `path`; the format follows the extension (.png, .svg, .pdf). The file is
// written to a temporary beside it and renamed, so a failure leaves nothing behind. Throws
// std::runtime_error naming the path on failure.
void render_snapshot(const SnapshotInput& input, const SnapshotOptions& options, const std::string& path);

}  // namespace grancorr::analyze
