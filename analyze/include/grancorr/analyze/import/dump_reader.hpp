#pragma once
// Reading LAMMPS / LIGGGHTS text dumps (`dump custom` per-atom and `dump local` files): plain or
// gzip-compressed, one file, a glob, or LAMMPS numbered files (`*` = timestep, `%` = processor),
// one frame at a time so that memory is O(one frame). Numbers are parsed with std::from_chars.
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace grancorr::analyze::import {

// Bad input found while importing: one line naming the file, frame and column.
struct ImportError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// The stream ended inside a frame (a dump cut short by a killed run): the frames before are whole.
struct TruncatedFrame : ImportError {
  using ImportError::ImportError;
};

// A text file read line by line through zlib, which reads gzip and plain files alike.
class TextFile {
 public:
  explicit TextFile(std::string path);
  ~TextFile();
  TextFile(const TextFile&) = delete;
  TextFile& operator=(const TextFile&) = delete;
  // The next line without its '\n' (valid until the next call); false at the end of the file.
  // unterminated() tells whether the line returned last had no '\n' (a file cut short).
  bool next_line(std::string_view& line);
  [[nodiscard]] bool unterminated() const noexcept { return unterminated_; }
  [[nodiscard]] std::int64_t line_number() const noexcept { return line_; }
  [[nodiscard]] std::uint64_t bytes() const noexcept { return bytes_; }  // uncompressed text consumed
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  bool refill();
  std::string path_;
  void* gz_ = nullptr;  // gzFile
  std::vector<char> buf_;
  std::size_t begin_ = 0, end_ = 0;
  bool eof_ = false, unterminated_ = false;
  std::int64_t line_ = 0;
  std::uint64_t bytes_ = 0;
};

// The files a dump pattern names, in reading order: each entry is a group of files read in
// lockstep (the per-processor parts `%` of one series), usually a single file.
std::vector<std::vector<std::string>> expand_dump_pattern(const std::string& pattern, const std::string& option);

// The simulation box of a frame, as LAMMPS defines it (the dump's bounds are the bounding box of
// a triclinic cell; xlo/xhi here are the cell's own).
struct DumpBox {
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0, zlo = 0, zhi = 0;
  double xy = 0, xz = 0, yz = 0;
  bool triclinic = false;
  std::string boundary;  // "pp pp pp"
  [[nodiscard]] double Lx() const noexcept { return xhi - xlo; }
  [[nodiscard]] double Ly() const noexcept { return yhi - ylo; }
};

struct DumpHeader {
  std::int64_t step = -1;
  double time = std::numeric_limits<double>::quiet_NaN();  // ITEM: TIME (dump_modify time yes)
  std::int64_t rows = 0;
  DumpBox box;
  std::vector<std::string> columns;  // after ITEM: ATOMS / ITEM: ENTRIES
  std::string item;                  // "ATOMS" or "ENTRIES"
};

// A series of dump frames from a pattern. Frame k's header, then its rows into the columns asked for.
class DumpStream {
 public:
  DumpStream(const std::string& pattern, std::string option);
  ~DumpStream();
  DumpStream(const DumpStream&) = delete;
  DumpStream& operator=(const DumpStream&) = delete;

  // Reads the next frame's header; false at the end of the series. Throws TruncatedFrame when
  // the series ends inside a header.
  bool next_header(DumpHeader& h);
  // Reads the rows of the frame whose header was read last: out[k] receives the values of column
  // wanted[k] (an index into the header's columns), names[k] its name for messages. Every value
  // must be a finite number.
  void read_rows(const std::vector<int>& wanted, const std::vector<std::string>& names,
                 std::vector<std::vector<double>>& out);
  // Where the current frame is, for messages: "FILE: frame K (step S)".
  [[nodiscard]] std::string where() const;
  [[nodiscard]] std::int64_t frame() const noexcept { return frame_; }  // index of the current frame
  [[nodiscard]] std::uint64_t bytes() const noexcept;                   // text read so far
  [[nodiscard]] const std::vector<std::string>& files() const noexcept { return all_files_; }
  [[nodiscard]] const std::string& option() const noexcept { return option_; }

 private:
  bool open_group(std::size_t g);
  bool read_part_header(TextFile& f, DumpHeader& h, bool first_line_read, std::string_view first);
  std::string option_;
  std::vector<std::vector<std::string>> groups_;
  std::vector<std::string> all_files_;
  std::size_t group_ = 0;
  std::vector<std::unique_ptr<TextFile>> parts_;
  std::vector<std::int64_t> part_rows_;
  std::uint64_t closed_bytes_ = 0;
  std::int64_t frame_ = -1;
  std::int64_t step_ = -1;
  std::string file_of_frame_;
  std::vector<std::string> columns_;
};

// Parses one number of a dump (std::from_chars); false when `text` is not wholly a number.
bool parse_number(std::string_view text, double& value) noexcept;

}  // namespace grancorr::analyze::import
