#include "grancorr/analyze/frames/frame_source.hpp"

#include <charconv>
#include <stdexcept>

#include "grancorr/formats/error.hpp"

namespace grancorr::analyze {

namespace {
std::int64_t parse_int(const std::string& text, const std::string& whole, std::int64_t fallback) {
  if (text.empty()) return fallback;
  std::int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size()) {
    throw std::invalid_argument("--frames '" + whole + "': '" + text +
                                "' is not an integer (expected START:STOP:STRIDE)");
  }
  return v;
}
}  // namespace

FrameSelection FrameSelection::parse(const std::string& text) {
  FrameSelection s;
  const auto c1 = text.find(':');
  if (c1 == std::string::npos) {  // a single frame
    s.start = parse_int(text, text, 0);
    s.stop = s.start + 1;
    return s;
  }
  const auto c2 = text.find(':', c1 + 1);
  s.start = parse_int(text.substr(0, c1), text, 0);
  s.stop = parse_int(text.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1), text, -1);
  if (c2 != std::string::npos) s.stride = parse_int(text.substr(c2 + 1), text, 1);
  if (s.start < 0) throw std::invalid_argument("--frames '" + text + "': START must be >= 0");
  if (s.stride < 1) throw std::invalid_argument("--frames '" + text + "': STRIDE must be >= 1");
  if (s.stop >= 0 && s.stop <= s.start) throw std::invalid_argument("--frames '" + text + "': STOP must exceed START");
  return s;
}

std::vector<std::int64_t> FrameSelection::indices(std::int64_t frames, const std::string& file) const {
  const std::int64_t stop_eff = stop < 0 ? frames : stop;
  if (start >= frames || stop_eff > frames) {
    throw std::out_of_range(file + ": frames " + std::to_string(start) + ":" + std::to_string(stop_eff) +
                            " outside the file's " + std::to_string(frames) + " frames");
  }
  std::vector<std::int64_t> out;
  for (std::int64_t t = start; t < stop_eff; t += stride) out.push_back(t);
  return out;
}

FrameSource::FrameSource(const std::vector<std::string>& paths, const FrameSelection& selection,
                         const FrameNeeds& needs)
    : paths_(paths), needs_(needs) {
  if (paths.empty()) throw std::invalid_argument("no input run given");
  runs_.reserve(paths.size());
  for (const auto& p : paths) runs_.emplace_back(p);
  for (std::size_t r = 0; r < runs_.size(); ++r) {
    const auto& run = runs_[r];
    using formats::Element;
    auto require = [&](bool asked, Element e, const char* object, const char* what) {
      if (asked && !run.has(e)) throw formats::FormatError(run.path(), object, std::string("absent: ") + what);
    };
    require(needs.force, Element::force, "/particles/grains/force", "this analysis needs per-grain forces");
    require(needs.velocity, Element::velocity, "/particles/grains/velocity", "this analysis needs velocities");
    require(needs.contacts, Element::contacts, "/contacts", "this analysis needs the contacts of each frame");
    require(needs.contact_velocities, Element::contact_velocities, "/contacts/velocity_normal_pre",
            "this analysis needs the pre-solve contact velocities");
    if (run.grains() != runs_.front().grains()) {
      throw formats::FormatError(run.path(), "/particles/grains",
                                 "pooled runs must have the same grain count (" + std::to_string(run.grains()) +
                                     " here, " + std::to_string(runs_.front().grains()) + " in " + paths.front() + ")");
    }
    for (auto t : selection.indices(run.frames(), run.path())) order_.emplace_back(r, t);
  }
}

FrameId FrameSource::id(std::size_t k) const {
  const auto [r, t] = order_.at(k);
  return {r, t};
}

formats::LeesEdwardsBox FrameSource::box(std::size_t k) const {
  const auto [r, t] = order_.at(k);
  return runs_[r].box(t);
}

Frame FrameSource::load(std::size_t k) const {
  const auto [r, t] = order_.at(k);
  const auto& run = runs_[r];
  Frame f;
  f.run = r;
  f.index = t;
  f.step = run.steps()[static_cast<std::size_t>(t)];
  f.time = run.times()[static_cast<std::size_t>(t)];
  f.box = run.box(t);
  f.position = run.position(t);
  if (needs_.force) f.force = run.force(t);
  if (needs_.velocity) f.velocity = run.velocity(t);
  if (needs_.contacts) f.contacts = run.contacts(t, needs_.contact_velocities);
  return f;
}

}  // namespace grancorr::analyze
