// grancorr-analyze snapshot RUN.h5: pictures of the force network of one frame or a series.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "grancorr/analyze/frames/frame_source.hpp"
#include "grancorr/analyze/pictures/snapshot.hpp"
#include "option_table.hpp"

namespace grancorr::analyze {

namespace {
struct SnapshotCommandOptions {
  std::string run;
  std::int64_t frame = -1;
  std::string frames;
  std::string out = "snapshot.png";
  int width = 1000;
};

// out.png and index 12 → out_00012.png
std::string numbered(const std::string& out, std::int64_t index) {
  const std::filesystem::path p(out);
  char buf[32];
  std::snprintf(buf, sizeof buf, "_%05lld", static_cast<long long>(index));
  return (p.parent_path() / (p.stem().string() + buf + p.extension().string())).string();
}
}  // namespace

void add_snapshot_command(CLI::App& app, CommandContext& /*ctx*/) {
  auto o = std::make_shared<SnapshotCommandOptions>();
  auto* sub =
      app.add_subcommand("snapshot",
                         "Draw one frame: grains as discs coloured by |total force| (colour bar), contact-force lines\n"
                         "between centres with width proportional to the normal force (drawn through the Lees-Edwards\n"
                         "boundary), and the shear direction. Format from the extension: .png, .svg, .pdf.");
  sub->add_option("run", o->run, "Trajectory file")->required();
  sub->add_option("--frame", o->frame, "Frame index to draw (default: the last frame)")->check(at_least(0));
  sub->add_option("--frames", o->frames, "START:STOP:STRIDE: a numbered series (OUT_00000.png, ...) for an animation")
      ->excludes("--frame");
  sub->add_option("-o,--out", o->out, "Output picture")->capture_default_str();
  sub->add_option("--width", o->width, "Picture width in pixels (height follows the box)")
      ->capture_default_str()
      ->check(CLI::Range(200, 20000));
  sub->callback([o] {
    formats::TrajectoryReader probe(o->run);
    const bool has_force = probe.has(formats::Element::force);
    const bool has_contacts = probe.has(formats::Element::contacts);
    FrameSelection sel;
    if (!o->frames.empty()) {
      sel = FrameSelection::parse(o->frames);
    } else {
      const std::int64_t t = o->frame < 0 ? probe.frames() - 1 : o->frame;
      if (t < 0 || t >= probe.frames()) {
        throw std::out_of_range(o->run + ": frame " + std::to_string(o->frame) + " outside the file's " +
                                std::to_string(probe.frames()) + " frames");
      }
      sel.start = t;
      sel.stop = t + 1;
    }
    FrameNeeds needs;
    needs.force = has_force;
    needs.contacts = has_contacts;
    FrameSource source({o->run}, sel, needs);
    const auto& run = source.run(0);
    for (std::size_t k = 0; k < source.size(); ++k) {
      const Frame f = source.load(k);
      SnapshotInput in;
      in.box = f.box;
      in.position = f.position;
      in.diameter = run.diameter();
      in.force = f.force;
      in.contacts = f.contacts;
      SnapshotOptions opt;
      opt.width = o->width;
      opt.title =
          "frame " + std::to_string(f.index) + "  step " + std::to_string(f.step) + "  t = " + std::to_string(f.time);
      const std::string path = o->frames.empty() ? o->out : numbered(o->out, f.index);
      render_snapshot(in, opt, path);
      std::printf("%s\n", path.c_str());
    }
  });
}

}  // namespace grancorr::analyze
