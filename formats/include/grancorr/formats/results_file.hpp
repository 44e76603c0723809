#pragma once
// Results files of the analyses: plain HDF5 groups of datasets and attributes, each analysis group
// carrying the provenance that produced it (inputs with their identity, all options, the command
// line, grancorr version and revision). Writing goes to a temporary file beside the target that is
// renamed over it at commit(): a failure or a kill never leaves a partial or corrupted result, and
// results already in the file survive (an update copies them first). The content of each group
// has a typed writer and reader in grancorr/formats/results/ (FORMAT.md, "Results files").
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grancorr/formats/trajectory.hpp"

namespace grancorr::formats {

namespace detail {
class ResultsAccess;  // the typed readers' access to the open file (formats/src/results_io.hpp)
}

// The analysis groups of a results file, one per grancorr-analyze subcommand (batch_run: the
// record of which groups a batch step computed, beside them in each run's results file).
enum class ResultsGroup { corr, xi, aniso, forces, batch, batch_run };
[[nodiscard]] std::string_view group_name(ResultsGroup g) noexcept;                       // "corr", "xi", ...
[[nodiscard]] std::optional<ResultsGroup> results_group(std::string_view name) noexcept;  // its inverse

// Identity of an input file: enough to tell whether a stored result is still up to date.
struct InputIdentity {
  std::string path;
  std::uint64_t size = 0;
  std::int64_t mtime_ns = 0;
  [[nodiscard]] static InputIdentity of(const std::string& path);  // throws FormatError if missing
  friend bool operator==(const InputIdentity&, const InputIdentity&) = default;
};

struct Provenance {
  std::string analysis;  // e.g. "corr"
  std::string command_line;
  std::string options_json;  // every option of the analysis, as JSON
  std::vector<InputIdentity> inputs;
};

// Removes the entries of `dir` named PREFIX<pid> (files or directories) whose process no longer
// exists: the temporaries of a writer killed during its commit, which nothing else would ever
// remove. A live process's entry is its work in progress and is kept. Never throws.
void remove_stale_temporaries(const std::string& dir, const std::string& prefix);

class ResultsWriter {
 public:
  enum class Mode { create, update };
  // update: start from the existing file's content (if any) so other analyses' groups are kept.
  ResultsWriter(const std::string& path, Mode mode);
  ~ResultsWriter();  // without commit(): the temporary file is removed, the target untouched
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;

  // Creates (replacing any previous one) the group /NAME with its provenance subgroup.
  void begin_group(const std::string& name, const Provenance& provenance);
  // Datasets and attributes by absolute path; intermediate groups are created.
  void write(const std::string& dataset, const std::vector<double>& data, const std::vector<std::uint64_t>& shape);
  void write(const std::string& dataset, const std::vector<std::int64_t>& data,
             const std::vector<std::uint64_t>& shape);
  void write_strings(const std::string& dataset, const std::vector<std::string>& data);
  void attribute(const std::string& object, const std::string& name, const ParameterValue& value);
  void commit();

  [[nodiscard]] const std::string& path() const noexcept;
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

struct DatasetValues {
  std::vector<double> data;
  std::vector<std::uint64_t> shape;
};

class ResultsReader {
 public:
  explicit ResultsReader(const std::string& path);
  ~ResultsReader();
  [[nodiscard]] const std::string& path() const noexcept;
  [[nodiscard]] bool has(ResultsGroup group) const;
  // Throws FormatError "FILE: /GROUP: no ... results in this file (run `grancorr-analyze ...` first)".
  void require(ResultsGroup group) const;
  [[nodiscard]] Provenance provenance(ResultsGroup group) const;
  [[nodiscard]] bool exists(const std::string& object) const;
  [[nodiscard]] DatasetValues read(const std::string& dataset) const;  // any numeric type, as double
  [[nodiscard]] std::vector<std::string> read_strings(const std::string& dataset) const;
  [[nodiscard]] ParameterValue attribute(const std::string& object, const std::string& name) const;
  [[nodiscard]] Provenance provenance(const std::string& group) const;
  struct Impl;

 private:
  friend class detail::ResultsAccess;
  std::unique_ptr<Impl> impl_;
};

}  // namespace grancorr::formats
