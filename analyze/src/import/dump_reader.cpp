#include "grancorr/analyze/import/dump_reader.hpp"

#include <glob.h>
#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <regex>

namespace grancorr::analyze::import {

namespace {

constexpr std::size_t buffer_bytes = std::size_t{1} << 22;  // 4 MiB of text per read: syscalls amortised
constexpr std::size_t max_line = std::size_t{1} << 26;      // a longer line is not a dump

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// Splits on blanks.
std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> w;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i])) ++i;
    const std::size_t b = i;
    while (i < s.size() && !is_space(s[i])) ++i;
    if (i > b) w.push_back(s.substr(b, i - b));
  }
  return w;
}

bool parse_int(std::string_view t, std::int64_t& v) {
  t = trim(t);
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

}  // namespace

bool parse_number(std::string_view t, double& v) noexcept {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);  // from_chars refuses a leading '+'
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

TextFile::TextFile(std::string path) : path_(std::move(path)) {
  gzFile g = gzopen(path_.c_str(), "rb");
  if (!g) throw ImportError(path_ + ": cannot open: " + std::strerror(errno));
  gzbuffer(g, 1u << 20);
  gz_ = g;
  buf_.resize(buffer_bytes);
}

TextFile::~TextFile() {
  if (gz_) gzclose(static_cast<gzFile>(gz_));
}

bool TextFile::refill() {
  if (eof_) return false;
  if (begin_ > 0) {  // keep the partial line at the front
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (end_ == buf_.size()) {
    if (buf_.size() >= max_line)
      throw ImportError(path_ + ": line " + std::to_string(line_ + 1) + ": longer than 64 MiB");
    buf_.resize(buf_.size() * 2);
  }
  const auto want = static_cast<unsigned>(std::min<std::size_t>(buf_.size() - end_, 1u << 30));
  const int got = gzread(static_cast<gzFile>(gz_), buf_.data() + end_, want);
  if (got < 0) {
    int code = 0;
    const char* msg = gzerror(static_cast<gzFile>(gz_), &code);
    // A gzip stream cut short ends with Z_BUF_ERROR: its text so far is read, the frame it cuts
    // is reported as truncated by the caller.
    if (code != Z_BUF_ERROR) throw ImportError(path_ + ": cannot read: " + (msg ? msg : "zlib error"));
    eof_ = true;
    return false;
  }
  if (got == 0) {
    eof_ = true;
    return false;
  }
  end_ += static_cast<std::size_t>(got);
  return true;
}

bool TextFile::next_line(std::string_view& line) {
  for (;;) {
    const char* b = buf_.data() + begin_;
    const void* nl = std::memchr(b, '\n', end_ - begin_);
    if (nl) {
      const auto len = static_cast<std::size_t>(static_cast<const char*>(nl) - b);
      line = std::string_view(b, len);
      begin_ += len + 1;
      bytes_ += len + 1;
      ++line_;
      unterminated_ = false;
      return true;
    }
    if (!refill()) {
      if (end_ > begin_) {  // a last line without '\n'
        line = std::string_view(buf_.data() + begin_, end_ - begin_);
        bytes_ += end_ - begin_;
        begin_ = end_;
        ++line_;
        unterminated_ = true;
        return true;
      }
      return false;
    }
  }
}

namespace {

// The regular expression of a glob / LAMMPS pattern, with a capture per `*`, `?` (the frame
// numbers) and `%` (the processor).
std::string pattern_regex(const std::string& p, std::vector<bool>& is_proc) {
  std::string r;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const char c = p[i];
    if (c == '*') {
      r += "(.*)";
      is_proc.push_back(false);
    } else if (c == '?') {
      r += "(.)";
      is_proc.push_back(false);
    } else if (c == '%') {
      r += "([0-9]+)";
      is_proc.push_back(true);
    } else if (c == '[') {
      const std::size_t e = p.find(']', i + 1);
      if (e == std::string::npos) {
        r += "\\[";
        continue;
      }
      std::string cls = p.substr(i + 1, e - i - 1);
      if (!cls.empty() && cls[0] == '!') cls[0] = '^';
      r += "[" + cls + "]";
      i = e;
    } else if (std::strchr(".^$|()+{}\\", c)) {
      r += '\\';
      r += c;
    } else {
      r += c;
    }
  }
  return r;
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Numbers compare as numbers (dump.100 before dump.1000), other text as text.
bool key_less(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) {
    if (a[k] == b[k]) continue;
    if (all_digits(a[k]) && all_digits(b[k])) {
      const std::string x = a[k].substr(std::min(a[k].find_first_not_of('0'), a[k].size()));
      const std::string y = b[k].substr(std::min(b[k].find_first_not_of('0'), b[k].size()));
      if (x.size() != y.size()) return x.size() < y.size();
      return x < y;
    }
    return a[k] < b[k];
  }
  return a.size() < b.size();
}

}  // namespace

std::vector<std::vector<std::string>> expand_dump_pattern(const std::string& pattern, const std::string& option) {
  if (pattern.find_first_of("*?[%") == std::string::npos) {
    if (!std::filesystem::is_regular_file(pattern)) throw ImportError(option + " '" + pattern + "': no such file");
    return {{pattern}};
  }
  std::string g = pattern;
  std::replace(g.begin(), g.end(), '%', '*');
  glob_t gl{};
  const int rc = ::glob(g.c_str(), GLOB_NOSORT, nullptr, &gl);
  std::vector<std::string> files;
  if (rc == 0)
    for (std::size_t k = 0; k < gl.gl_pathc; ++k) files.emplace_back(gl.gl_pathv[k]);
  ::globfree(&gl);
  if (files.empty()) throw ImportError(option + " '" + pattern + "': no file matches");
  std::vector<bool> is_proc;
  const std::regex re(pattern_regex(pattern, is_proc));
  // series key (the non-processor captures) → processor → file
  std::vector<std::pair<std::vector<std::string>, std::map<std::int64_t, std::string>>> series;
  for (const auto& f : files) {
    std::smatch m;
    if (!std::regex_match(f, m, re)) continue;  // e.g. a '%' glob match that is not a number
    std::vector<std::string> key;
    std::int64_t proc = 0;
    for (std::size_t k = 0; k < is_proc.size(); ++k) {
      if (is_proc[k])
        proc = std::stoll(m[k + 1].str());
      else
        key.push_back(m[k + 1].str());
    }
    auto it = std::find_if(series.begin(), series.end(), [&](const auto& s) { return s.first == key; });
    if (it == series.end()) {
      series.push_back({key, {}});
      it = series.end() - 1;
    }
    it->second[proc] = f;
  }
  if (series.empty()) throw ImportError(option + " '" + pattern + "': no file matches");
  std::sort(series.begin(), series.end(), [](const auto& a, const auto& b) { return key_less(a.first, b.first); });
  std::vector<std::vector<std::string>> out;
  const std::size_t procs = series.front().second.size();
  for (const auto& [key, parts] : series) {
    if (parts.size() != procs)
      throw ImportError(option + " '" + pattern + "': " + parts.begin()->second + " has " +
                        std::to_string(parts.size()) + " processor files, the first frame " + std::to_string(procs));
    std::vector<std::string> group;
    for (const auto& [p, f] : parts) group.push_back(f);
    out.push_back(std::move(group));
  }
  return out;
}

DumpStream::DumpStream(const std::string& pattern, std::string option)
    : option_(std::move(option)), groups_(expand_dump_pattern(pattern, option_)) {
  for (const auto& g : groups_) all_files_.insert(all_files_.end(), g.begin(), g.end());
  open_group(0);
}

DumpStream::~DumpStream() = default;

bool DumpStream::open_group(std::size_t g) {
  for (const auto& p : parts_) closed_bytes_ += p->bytes();
  parts_.clear();
  group_ = g;
  if (g >= groups_.size()) return false;
  for (const auto& f : groups_[g]) parts_.push_back(std::make_unique<TextFile>(f));
  return true;
}

std::uint64_t DumpStream::bytes() const noexcept {
  std::uint64_t b = closed_bytes_;
  for (const auto& p : parts_) b += p->bytes();
  return b;
}

std::string DumpStream::where() const {
  return file_of_frame_ + ": frame " + std::to_string(frame_) + " (step " + std::to_string(step_) + ")";
}

bool DumpStream::read_part_header(TextFile& f, DumpHeader& h, bool have_first, std::string_view first) {
  std::string_view line;
  auto need = [&](const char* what) {
    if (!f.next_line(line) || f.unterminated())
      throw TruncatedFrame(f.path() + ": frame " + std::to_string(frame_) + ": the file ends inside the header (" +
                           what + ")");
    return line;
  };
  auto bad = [&](const std::string& what) {
    throw ImportError(f.path() + ": line " + std::to_string(f.line_number()) + ": " + what);
  };
  if (!have_first) {
    do {
      if (!f.next_line(line)) return false;
    } while (trim(line).empty());
    first = line;
  }
  if (trim(first) != "ITEM: TIMESTEP")
    bad("expected 'ITEM: TIMESTEP', found '" + std::string(trim(first).substr(0, 60)) + "'");
  if (!parse_int(need("timestep"), h.step) || h.step < 0)
    bad("not a timestep: '" + std::string(line.substr(0, 40)) + "'");
  h.time = std::numeric_limits<double>::quiet_NaN();
  h.columns.clear();
  for (;;) {
    std::string_view item = trim(need("ITEM"));
    if (item.substr(0, 6) != "ITEM: ") bad("expected an ITEM line, found '" + std::string(item.substr(0, 60)) + "'");
    item.remove_prefix(6);
    if (item == "TIME") {
      if (!parse_number(trim(need("time")), h.time)) bad("not a time");
    } else if (item == "UNITS") {
      need("units");
    } else if (item.substr(0, 9) == "NUMBER OF") {
      if (!parse_int(need("count"), h.rows) || h.rows < 0) bad("not a count");
    } else if (item.substr(0, 10) == "BOX BOUNDS") {
      auto w = words(item.substr(10));
      h.box.triclinic = !w.empty() && w[0] == "xy";
      h.box.boundary.clear();
      for (std::size_t k = h.box.triclinic ? 3 : 0; k < w.size(); ++k)
        h.box.boundary += (h.box.boundary.empty() ? "" : " ") + std::string(w[k]);
      double v[3][3] = {};
      for (auto& row : v) {
        auto x = words(need("box bounds"));
        if (x.size() != (h.box.triclinic ? 3u : 2u))
          bad("box bounds: expected " + std::to_string(h.box.triclinic ? 3 : 2) + " numbers");
        for (std::size_t k = 0; k < x.size(); ++k)
          if (!parse_number(x[k], row[k]) || !std::isfinite(row[k])) bad("box bounds: not a finite number");
      }
      DumpBox& b = h.box;
      b.xy = v[0][2];
      b.xz = v[1][2];
      b.yz = v[2][2];
      // LAMMPS writes the bounding box of a triclinic cell (Howto triclinic): undo it.
      b.xlo = v[0][0] - std::min({0.0, b.xy, b.xz, b.xy + b.xz});
      b.xhi = v[0][1] - std::max({0.0, b.xy, b.xz, b.xy + b.xz});
      b.ylo = v[1][0] - std::min(0.0, b.yz);
      b.yhi = v[1][1] - std::max(0.0, b.yz);
      b.zlo = v[2][0];
      b.zhi = v[2][1];
    } else if (item.substr(0, 5) == "ATOMS" || item.substr(0, 7) == "ENTRIES") {
      h.item = item.substr(0, 5) == "ATOMS" ? "ATOMS" : "ENTRIES";
      for (auto w : words(item.substr(h.item.size()))) h.columns.emplace_back(w);
      return true;
    } else {
      bad("unknown item 'ITEM: " + std::string(item.substr(0, 40)) + "'");
    }
  }
}

bool DumpStream::next_header(DumpHeader& h) {
  ++frame_;
  for (;;) {
    if (parts_.empty()) return false;
    DumpHeader first;
    if (!read_part_header(*parts_[0], first, false, {})) {
      if (!open_group(group_ + 1)) return false;
      continue;
    }
    part_rows_.assign(parts_.size(), 0);
    part_rows_[0] = first.rows;
    file_of_frame_ = parts_[0]->path();
    for (std::size_t p = 1; p < parts_.size(); ++p) {
      DumpHeader other;
      if (!read_part_header(*parts_[p], other, false, {}))
        throw TruncatedFrame(parts_[p]->path() + ": frame " + std::to_string(frame_) + " (step " +
                             std::to_string(first.step) + ") missing: the processor files end at different frames");
      if (other.step != first.step || other.columns != first.columns)
        throw ImportError(parts_[p]->path() + ": frame " + std::to_string(frame_) + ": step " +
                          std::to_string(other.step) + " and columns must match " + parts_[0]->path() + " (step " +
                          std::to_string(first.step) + ")");
      part_rows_[p] = other.rows;
      first.rows += other.rows;
    }
    h = std::move(first);
    step_ = h.step;
    columns_ = h.columns;
    return true;
  }
}

void DumpStream::read_rows(const std::vector<int>& wanted, const std::vector<std::string>& names,
                           std::vector<std::vector<double>>& out) {
  const std::size_t ncol = columns_.size();
  // Column c of a row goes to out[slot[c]] (−1: skipped).
  std::vector<int> slot(ncol, -1);
  for (std::size_t k = 0; k < wanted.size(); ++k) slot[static_cast<std::size_t>(wanted[k])] = static_cast<int>(k);
  std::int64_t total = 0;
  for (auto r : part_rows_) total += r;
  out.resize(wanted.size());
  for (auto& o : out) {
    o.clear();
    o.reserve(static_cast<std::size_t>(std::min<std::int64_t>(total, 1 << 24)));
  }
  for (std::size_t p = 0; p < parts_.size(); ++p) {
    TextFile& f = *parts_[p];
    for (std::int64_t r = 0; r < part_rows_[p]; ++r) {
      std::string_view line;
      if (!f.next_line(line) || f.unterminated())
        throw TruncatedFrame(f.path() + ": frame " + std::to_string(frame_) + " (step " + std::to_string(step_) +
                             "): the file ends after " + std::to_string(r) + " of its " +
                             std::to_string(part_rows_[p]) + " rows");
      const char* s = line.data();
      const char* e = s + line.size();
      std::size_t c = 0;
      while (true) {
        while (s < e && is_space(*s)) ++s;
        if (s == e) break;
        const char* b = s;
        while (s < e && !is_space(*s)) ++s;
        if (c < ncol && slot[c] >= 0) {
          double v = 0;
          if (*b == '+') ++b;
          const auto res = std::from_chars(b, s, v);
          if (res.ec != std::errc() || res.ptr != s || !std::isfinite(v)) {
            throw ImportError(f.path() + ": frame " + std::to_string(frame_) + " (step " + std::to_string(step_) +
                              "), line " + std::to_string(f.line_number()) + ", column '" +
                              names[static_cast<std::size_t>(slot[c])] + "': not a finite number ('" +
                              std::string(b, std::min<std::size_t>(static_cast<std::size_t>(s - b), 30)) + "')");
          }
          out[static_cast<std::size_t>(slot[c])].push_back(v);
        }
        ++c;
      }
      if (c != ncol)
        throw ImportError(f.path() + ": frame " + std::to_string(frame_) + " (step " + std::to_string(step_) +
                          "), line " + std::to_string(f.line_number()) + ": " + std::to_string(c) +
                          " values, the header names " + std::to_string(ncol) + " columns");
    }
  }
}

}  // namespace grancorr::analyze::import
