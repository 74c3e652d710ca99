// The name tables (names.h): every value of every enum prints a distinct name that parses back to it,
// the names are the ones docs/rig-format.md and the CLI's --help spell, and anything else is refused.
#include "wrinkles/names.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "wrinkles/blend.h"
#include "wrinkles/curves.h"
#include "wrinkles/normal_map.h"
#include "wrinkles/topology.h"

namespace wr {
namespace {

template <NamedEnum E>
void expect_round_trip(size_t expected_values) {
  const auto table = name_table(E{});
  EXPECT_EQ(table.size(), expected_values);
  std::set<std::string> names;
  for (const auto& [value, name] : table) {
    EXPECT_STREQ(to_string(value), name);
    E parsed{};
    ASSERT_TRUE(parse_name(name, parsed)) << name;
    EXPECT_EQ(parsed, value) << name;
    EXPECT_TRUE(names.insert(name).second) << name << " is used twice";
  }
  E untouched = table[0].value;
  EXPECT_FALSE(parse_name("", untouched));
  EXPECT_FALSE(parse_name(std::string(table[0].name) + " ", untouched));  // exact match only
  EXPECT_EQ(untouched, table[0].value);
}

TEST(Names, EveryEnumRoundTrips) {
  expect_round_trip<Blend>(5);
  expect_round_trip<Smoothing>(4);
  expect_round_trip<Green>(2);
  expect_round_trip<Interpolation>(3);
}

TEST(Names, SpellTheDocumentedNames) {
  // The spellings of docs/rig-format.md, written out by hand here.
  EXPECT_STREQ(to_string(Blend::partial_derivative), "partial-derivative");
  EXPECT_STREQ(to_string(Smoothing::vertex_index), "vertex-index");
  EXPECT_STREQ(to_string(Green::directx), "directx");
  EXPECT_STREQ(to_string(Interpolation::cubic), "cubic");
  Blend b = Blend::whiteout;
  EXPECT_FALSE(parse_name("overlay", b));
  EXPECT_FALSE(parse_name("Whiteout", b));  // case-sensitive, as the rig format says
  EXPECT_EQ(b, Blend::whiteout);
}

TEST(Names, ListsForMessages) {
  EXPECT_EQ(name_list<Green>(), "opengl, directx");
  EXPECT_EQ(name_list<Interpolation>(" or "), "step, linear or cubic");
  EXPECT_EQ(name_list<Smoothing>(" or "), "angle, uniform, none or vertex-index");
}

TEST(Names, AValueOutsideTheTablePrintsAQuestionMark) { EXPECT_STREQ(to_string(Blend(200)), "?"); }

}  // namespace
}  // namespace wr
