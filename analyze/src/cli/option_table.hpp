#pragma once
// One table per subcommand declares each of its options once: its names on the command line, the
// field of the command's options struct it sets, its help and what a valid value is. The table
// registers the options on the CLI11 app (defaults shown, checks run as the option is parsed: a
// bad value ends with one line naming the option and exit code 2, before any work) and writes the
// provenance JSON of every option, so none can be left out. An option's default is its field's
// initialiser and nothing else (library defaults: initialise from the library's options struct).
//
//   struct Opts { std::string method = "auto"; double dl = NaN; bool compensate = true; bool json = false; };
//   const OptionTable<Opts> table{
//       {"--method", &Opts::method, "direct or fft", one_of({"direct", "fft"})},
//       {"--dl", &Opts::dl, "bin width (default: sigma/20)", positive()},  // dl = NaN: not given
//       {"--no-compensate", switch_off(&Opts::compensate), "do not divide by the window"},  // key "compensate"
//       {"--json", &Opts::json, "JSON on stdout"}};                                          // a flag: bool field
//   table.add_to(*sub, *opts);                             // add_NAME_command
//   make_provenance("NAME", line, table.provenance(used), inputs);  // used: the options as run
//
// Floating-point options accept finite values only. An option whose default is computed from
// the data has a default its check refuses (NaN, or 0 for a positive()), never a valid value
// that means something else: an explicit --dl 0 is an error, not "the default". A hidden --print-option-table prints
// the table (names and provenance keys) as JSON and exits: tests compare it with --help and the provenance written.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <initializer_list>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "command_support.hpp"
#include "commands.hpp"

namespace grancorr::analyze {

// The provenance key of an option: its first long name (or a positional's name) without the
// leading dashes, '-' → '_' ("-o,--output" → "output", "--check-forces" → "check_forces"); for a
// switch_off flag without its "no" ("--no-compensate" → "compensate", "--oz-no-background" →
// "oz_background"), the key of the field it clears. The only place a key is derived.
std::string provenance_key(const std::string& names, bool switch_off);

// What a valid value is, checked by CLI11 on the text of the option as it is parsed.
struct Check {
  Check() = default;
  Check(CLI::Validator v)
      : validator(std::move(v)) {}  // NOLINT(google-explicit-constructor): table entries read better
  std::optional<CLI::Validator> validator;
  bool required = false;
};
inline const Check required = [] {
  Check c;
  c.required = true;
  return c;
}();
// A finite number ≥ min / > 0 / in [lo, hi] (the text is read as a double; integer options then
// reject a fraction at conversion).
CLI::Validator at_least(double min);
CLI::Validator positive();
CLI::Validator in_range(double lo, double hi);
// Bounds that keep a count option from asking for absurd memory or time before any work: bins
// of a histogram (10^6 bins are 8 MB per array) and bootstrap replicates.
inline constexpr double max_bins = 1e6;
inline constexpr double max_replicates = 1e6;
// One of the given words.
CLI::Validator one_of(const std::vector<std::string>& words);
// Accepted when parse(text) does not throw; else its message (library parsers, e.g. estimator lists).
CLI::Validator parsed_by(std::function<void(const std::string&)> parse, std::string description = "");
// A length or a file: text that reads as a number must be a finite number > 0; other text is a
// path, checked by the command (e.g. --xi-el).
CLI::Validator positive_or_path();
// A finite number (added to every floating-point option).
CLI::Validator finite_number();

// A flag that clears a bool field (default true): "--no-compensate" sets compensate = false.
template <class O>
struct SwitchOff {
  bool O::*field;
};
template <class O>
SwitchOff<O> switch_off(bool O::*field) {
  return {field};
}

template <class O>
class OptionEntry {
 public:
  // A value option, a positional (names without a dash) or, for a bool field, a flag that sets it.
  // record (optional): the provenance value of the field (default: the field as JSON, num() for doubles).
  template <class T, class Record = std::nullptr_t>
  OptionEntry(std::string names, T O::*field, std::string help, Check check = {}, Record record = nullptr)
      : names_(std::move(names)), key_(provenance_key(names_, false)) {
    add_ = [names = names_, field, help = std::move(help), check](CLI::App& app, O& o) {
      CLI::Option* opt = nullptr;
      if constexpr (std::is_same_v<T, bool>) {
        opt = app.add_flag(names, o.*field, help);
      } else {
        opt = app.add_option(names, o.*field, help);
        if (shows_default(o.*field)) opt->capture_default_str();
        if constexpr (std::is_floating_point_v<T>) opt->check(finite_number());
      }
      if (check.validator) {
        opt->check(*check.validator);
        // A default the check refuses is "not given" (e.g. --dl: sigma/20): the help says what happens.
        if (std::string d = opt->get_default_str(); !d.empty() && !(*check.validator)(d).empty()) opt->default_str("");
      }
      if (check.required) opt->required();
    };
    if constexpr (std::is_same_v<Record, std::nullptr_t>) {
      record_ = [field](const O& o) { return value_json(o.*field); };
    } else {
      record_ = [field, record](const O& o) { return nlohmann::json(record(o.*field)); };
    }
  }
  // A flag clearing a bool field; its key is the field's (provenance_key).
  OptionEntry(std::string names, SwitchOff<O> off, std::string help)
      : names_(std::move(names)), key_(provenance_key(names_, true)) {
    add_ = [names = names_, field = off.field, help = std::move(help)](CLI::App& app, O& o) {
      app.add_flag_callback(
          names, [&o, field] { o.*field = false; }, help);
    };
    record_ = [field = off.field](const O& o) { return nlohmann::json(o.*field); };
  }

  [[nodiscard]] const std::string& names() const noexcept { return names_; }
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  void add_to(CLI::App& app, O& o) const { add_(app, o); }
  [[nodiscard]] nlohmann::json record(const O& o) const { return record_(o); }

 private:
  template <class T>
  static bool shows_default(const T& v) {  // NaN and empty mean "not given": the help says what happens
    if constexpr (std::is_floating_point_v<T>)
      return !std::isnan(v);
    else if constexpr (requires { v.empty(); })
      return !v.empty();
    else
      return true;
  }
  template <class T>
  static nlohmann::json value_json(const T& v) {
    if constexpr (std::is_floating_point_v<T>)
      return num(static_cast<double>(v));
    else
      return nlohmann::json(v);
  }

  std::string names_, key_;
  std::function<void(CLI::App&, O&)> add_;
  std::function<nlohmann::json(const O&)> record_;
};

template <class O>
class OptionTable {
 public:
  OptionTable(std::initializer_list<OptionEntry<O>> entries) : OptionTable(std::vector<OptionEntry<O>>(entries)) {}
  // Rows put together by a function (e.g. the options several subcommands share).
  explicit OptionTable(std::vector<OptionEntry<O>> entries) : entries_(std::move(entries)) {
    std::set<std::string> keys;
    for (const auto& e : entries_)
      if (!keys.insert(e.key()).second) throw std::logic_error("option table: two options record '" + e.key() + "'");
  }

  // Registers every option on `app`, writing into `o` (which must outlive the parse).
  void add_to(CLI::App& app, O& o) const {
    for (const auto& e : entries_) e.add_to(app, o);
    app.add_flag_callback(
           "--print-option-table",
           [this] {
             std::printf("%s\n", names_json().dump(2).c_str());
             throw CLI::Success();
           },
           "the options and their provenance keys as JSON (for tests)")
        ->group("");  // hidden
  }

  // Every option of `o` as JSON, by provenance key.
  [[nodiscard]] nlohmann::json provenance(const O& o) const {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& e : entries_) j[e.key()] = e.record(o);
    return j;
  }

  // [{"names": "-o,--output", "key": "output"}, ...] in table order.
  [[nodiscard]] nlohmann::json names_json() const {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : entries_) a.push_back({{"names", e.names()}, {"key", e.key()}});
    return a;
  }

 private:
  std::vector<OptionEntry<O>> entries_;
};

// Registers the subcommand `name` with every option of `table`; its callback runs `run` on the
// parsed options unless the context only checks them (batch's check of --corr-args and the like).
// Returns the subcommand, for relations between options (excludes) that a table does not express.
template <class O, class Run>
CLI::App* add_table_command(CLI::App& app, CommandContext& ctx, const std::string& name, const std::string& description,
                            const OptionTable<O>& table, Run run) {
  auto options = std::make_shared<O>();
  auto* sub = app.add_subcommand(name, description);
  table.add_to(*sub, *options);
  sub->callback([options, &ctx, run] {
    if (!ctx.check_only) run(*options, ctx);
  });
  return sub;
}

}  // namespace grancorr::analyze
