// The typed options table: defaults, ranges, choices, nested tables, unknown keys, --help-config.
#include <gtest/gtest.h>

#include "handsight/core/options.hpp"

namespace handsight {
namespace {

enum class Mode { Fast, Exact };
struct Inner {
  double gain = 1.5;
};
struct Opts {
  int radius = 5;
  bool draw = true;
  std::string name = "left";
  Mode mode = Mode::Exact;
  Inner inner;
};

const OptionSchema<Inner>& inner_schema() {
  static const auto s = OptionSchema<Inner>("test").add("gain", &Inner::gain, 0.0, 10.0, "dB", "output gain");
  return s;
}
const OptionSchema<Opts>& schema() {
  static const auto s =
      OptionSchema<Opts>("test")
          .add("radius", &Opts::radius, 1, 100, "px", "search radius")
          .add("draw", &Opts::draw, "draw the overlay")
          .add("name", &Opts::name, "camera name")
          .add_choice("mode", &Opts::mode, {{"fast", Mode::Fast}, {"exact", Mode::Exact}}, "speed or exactness")
          .include(&Opts::inner, inner_schema());
  return s;
}

std::string error_of(const Config& c) {
  try {
    schema().read(c);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Options, AnEmptyConfigGivesTheStructsDefaults) {
  const Opts o = schema().read(Config());
  EXPECT_EQ(o.radius, 5);
  EXPECT_TRUE(o.draw);
  EXPECT_EQ(o.name, "left");
  EXPECT_EQ(o.mode, Mode::Exact);
  EXPECT_DOUBLE_EQ(o.inner.gain, 1.5);
}

TEST(Options, SetValuesAreReadIntoTheirFieldsAndNestedTables) {
  Config c;
  c.set_override("radius=42");
  c.set_override("draw=off");
  c.set_override("name=right");
  c.set_override("mode=fast");
  c.set_override("gain=2.25");
  const Opts o = schema().read(c);
  EXPECT_EQ(o.radius, 42);
  EXPECT_FALSE(o.draw);
  EXPECT_EQ(o.name, "right");
  EXPECT_EQ(o.mode, Mode::Fast);
  EXPECT_DOUBLE_EQ(o.inner.gain, 2.25);
}

TEST(Options, OutOfRangeAndMalformedValuesNameTheKeyAndTheRange) {
  for (const auto& [kv, expect] :
       {std::pair{"radius=0", "radius must be in [1, 100] px, got 0"},
        std::pair{"radius=101", "radius must be in [1, 100]"}, std::pair{"gain=nan", "gain must be in [0, 10]"},
        std::pair{"mode=slow", "mode must be one of fast|exact, got 'slow'"}, std::pair{"radius=abc", "radius"},
        std::pair{"draw=maybe", "draw"}}) {
    Config c;
    c.set_override(kv);
    const std::string e = error_of(c);
    EXPECT_NE(e.find(expect), std::string::npos) << kv << " -> " << e;
  }
}

TEST(Options, TheTableListsEveryKeyWithDefaultRangeUnitAndDoc) {
  const auto& rows = schema().rows();
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].key, "radius");
  EXPECT_EQ(rows[0].value, "5");
  EXPECT_EQ(rows[0].range, "[1, 100]");
  EXPECT_EQ(rows[0].unit, "px");
  EXPECT_EQ(rows[3].value, "exact");
  EXPECT_EQ(rows[3].range, "fast|exact");
  EXPECT_EQ(rows[4].key, "gain");
  const std::string text = format_option_table(rows);
  for (const char* s : {"radius", "search radius (px)", "[0, 10]", "fast|exact", "true|false"})
    EXPECT_NE(text.find(s), std::string::npos) << s << "\n" << text;
  EXPECT_EQ(option_table_json(rows).size(), 5u);
}

TEST(Options, LiveMarksTheRowAddedLastAndTheTableSaysSo) {
  struct O {
    int a = 1, b = 2;
  };
  const auto s = OptionSchema<O>("t").add("a", &O::a, 0, 9, "", "first").add("b", &O::b, 0, 9, "", "second").live();
  ASSERT_EQ(s.rows().size(), 2u);
  EXPECT_FALSE(s.rows()[0].live);
  EXPECT_TRUE(s.rows()[1].live);
  EXPECT_EQ(s.rows()[1].to_json()["live"], true);
  EXPECT_EQ(s.rows()[0].to_json()["live"], false);
  EXPECT_NE(format_option_table(s.rows()).find("second [live]"), std::string::npos) << format_option_table(s.rows());
  EXPECT_THROW(OptionSchema<O>("t").live(), Error);
}

TEST(Options, AnUnknownKeyIsAnErrorThatSuggestsTheNearestKey) {
  Config c;
  c.set_override("raduis=3");
  try {
    check_known_keys(c, schema().rows(), "test");
    FAIL() << "unknown key accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'raduis'"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'radius'"), std::string::npos) << m;
  }
  Config ok;
  ok.set_override("radius=3");
  EXPECT_NO_THROW(check_known_keys(ok, schema().rows(), "test"));
}

}  // namespace
}  // namespace handsight
