// Units of a model: given, guessed from the size, refused when implausible (issue 22).
#include <cmath>

#include <gtest/gtest.h>

#include "model/units.hpp"

namespace tofnav::model {
namespace {

TEST(Units, ParsesTheThreeNamesAndNothingElse) {
  EXPECT_EQ(parse_units("mm"), Units::mm);
  EXPECT_EQ(parse_units("m"), Units::m);
  EXPECT_EQ(parse_units("in"), Units::in);
  EXPECT_FALSE(parse_units("cm"));
  EXPECT_FALSE(parse_units("MM"));
  EXPECT_FALSE(parse_units(""));
}

TEST(Units, AModel0Point4UnitsLongIsInMetres) {
  const auto c = choose_units(0.403, std::nullopt);
  ASSERT_TRUE(c) << c.error();
  EXPECT_EQ(c->units, Units::m);
  EXPECT_TRUE(c->guessed);
  EXPECT_DOUBLE_EQ(c->size_mm, 403.0);
}

TEST(Units, SizesGuessMillimetresThenMetresThenInches) {
  EXPECT_EQ(choose_units(403, std::nullopt)->units, Units::mm);
  EXPECT_EQ(choose_units(1.2, std::nullopt)->units, Units::m);
  EXPECT_EQ(choose_units(15.9, std::nullopt)->units, Units::in);  // 404 mm
}

TEST(Units, GivenUnitsAreTakenWhenTheSizeIsPlausible) {
  const auto c = choose_units(15.9, Units::in);
  ASSERT_TRUE(c);
  EXPECT_FALSE(c->guessed);
  EXPECT_NEAR(c->size_mm, 403.86, 1e-9);
}

TEST(Units, AnImplausibleSizeIsRefusedNamingIt) {
  const auto tiny = choose_units(0.403, Units::mm);
  ASSERT_FALSE(tiny);
  EXPECT_NE(tiny.error().find("0.403 mm"), std::string::npos) << tiny.error();
  EXPECT_NE(tiny.error().find("20..1500 mm"), std::string::npos) << tiny.error();
  const auto huge = choose_units(250000, std::nullopt);
  ASSERT_FALSE(huge);
  EXPECT_NE(huge.error().find("2.5e+05"), std::string::npos) << huge.error();
  EXPECT_FALSE(choose_units(0, std::nullopt));
  EXPECT_FALSE(choose_units(std::nan(""), std::nullopt));
  EXPECT_FALSE(choose_units(1e-3, std::nullopt));
}

}  // namespace
}  // namespace tofnav::model
