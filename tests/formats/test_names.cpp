// formats::Named tables (grancorr/formats/names.hpp): one table serves both directions, the first
// name of a value is its name, aliases after it only parse.
#include <catch2/catch.hpp>

#include <stdexcept>

#include "grancorr/formats/names.hpp"
#include "grancorr/formats/sweep_manifest.hpp"

using namespace grancorr;

namespace {
enum class Colour { red, green };
constexpr formats::Named<Colour> colours[] = {{"red", Colour::red}, {"green", Colour::green}, {"r", Colour::red}};
}  // namespace

TEST_CASE("name_of gives the first name, value_of every name, and unknown names and values say so",
          "[formats][names]") {
  CHECK(formats::name_of(colours, Colour::red) == "red");
  CHECK(formats::name_of(colours, Colour::green) == "green");
  CHECK(formats::value_of(colours, "r") == Colour::red);
  CHECK(formats::value_of(colours, "green") == Colour::green);
  CHECK_FALSE(formats::value_of(colours, "Red").has_value());
  CHECK_FALSE(formats::value_of(colours, "").has_value());
  CHECK(formats::name_of(colours, static_cast<Colour>(7)) == "?");
  static_assert(formats::name_of(colours, Colour::green) == "green");  // usable at compile time
}

TEST_CASE("sweep statuses by their table: the words of sweep.json", "[formats][names][sweep]") {
  using formats::SweepRunStatus;
  CHECK(std::string(formats::status_name(SweepRunStatus::pending)) == "pending");
  CHECK(std::string(formats::status_name(SweepRunStatus::done)) == "done");
  CHECK(std::string(formats::status_name(SweepRunStatus::failed)) == "failed");
  CHECK(formats::parse_sweep_status("failed") == SweepRunStatus::failed);
  CHECK_THROWS_WITH(formats::parse_sweep_status("Done"), "status 'Done': not one of pending, done, failed");
}
