// The plant factory: names, configurations, scalings and the errors that name what is wrong.

#include "plants/registry.h"

#include <gtest/gtest.h>

#include <limits>

#include "tests/plants/test_util.h"

namespace gradeflow::plants {
namespace {

using test::ExpectThrowsWith;

TEST(Registry, ListsPlantsAndTheirConfigurationsDefaultFirst) {
  EXPECT_EQ(PlantNames(), (std::vector<std::string>{"quadtank", "helicopter", "double-integrator"}));
  EXPECT_EQ(Configs("quadtank"), (std::vector<std::string>{"thesis-ch3", "thesis-ch4", "table-3.1"}));
  EXPECT_EQ(Configs("helicopter"), (std::vector<std::string>{"thesis-ch4"}));
  EXPECT_EQ(MakePlant("quadtank")->config(), "thesis-ch3");
  EXPECT_EQ(MakePlant("quadtank", "thesis-ch4")->config(), "thesis-ch4");
  EXPECT_EQ(MakePlant("helicopter")->num_states(), 6);
  EXPECT_EQ(MakePlant("double-integrator")->num_states(), 2);
}

TEST(Registry, UnknownPlantIsAnErrorListingThePlants) {
  ExpectThrowsWith<std::invalid_argument>([] { MakePlant("quad-tank"); },
                                          {"unknown plant 'quad-tank'", "quadtank", "helicopter"});
  ExpectThrowsWith<std::invalid_argument>([] { Configs("nope"); }, {"unknown plant 'nope'"});
}

TEST(Registry, UnknownConfigurationIsAnErrorNamingPlantAndConfigurations) {
  ExpectThrowsWith<std::invalid_argument>(
      [] { MakePlant("quadtank", "thesis-ch9"); },
      {"plant 'quadtank'", "no configuration 'thesis-ch9'", "thesis-ch3, thesis-ch4, table-3.1"});
}

TEST(Registry, UnknownParameterIsAnErrorListingTheParameters) {
  ExpectThrowsWith<std::invalid_argument>(
      [] { MakePlant("quadtank", "", {{"a5", 1.1}}); },
      {"plant 'quadtank' (thesis-ch3)", "no parameter 'a5'", "a1, a2, a3, a4", "gamma1"});
  ExpectThrowsWith<std::invalid_argument>(
      [] { MakePlant("quadtank", "", {{"a1", std::numeric_limits<double>::infinity()}}); },
      {"'a1'", "not a finite number"});
}

TEST(Registry, ScalingsMultiplyInOrderAndAreRecorded) {
  const auto p = MakePlant("quadtank", "thesis-ch4", {{"k1", 1.1}, {"gamma2", 0.5}, {"k1", 2}});
  EXPECT_DOUBLE_EQ(p->parameter("k1"), 3.33 * 1.1 * 2);
  EXPECT_DOUBLE_EQ(p->parameter("gamma2"), 0.175);
  EXPECT_EQ(p->parameter("k2"), 3.35);
  ASSERT_EQ(p->scalings().size(), 3u);
  EXPECT_EQ(p->scalings()[1].parameter, "gamma2");
  const auto h = MakePlant("helicopter", "", {{"Jt", 0.9}});
  EXPECT_DOUBLE_EQ(h->parameter("Jt"), 0.91 * 0.9);
}

TEST(Registry, ParsesScalingTextAndRejectsMalformedText) {
  const ParameterScaling s = ParseScaling("a1*1.05");
  EXPECT_EQ(s.parameter, "a1");
  EXPECT_EQ(s.factor, 1.05);
  const ParameterScaling t = ParseScaling(" gamma2 * 0.9 ");
  EXPECT_EQ(t.parameter, "gamma2");
  EXPECT_EQ(t.factor, 0.9);
  ExpectThrowsWith<std::invalid_argument>([] { ParseScaling("a1=1.05"); }, {"'a1=1.05'", "no '*'"});
  ExpectThrowsWith<std::invalid_argument>([] { ParseScaling("*1.05"); }, {"no parameter name"});
  ExpectThrowsWith<std::invalid_argument>([] { ParseScaling("a1*"); }, {"no factor"});
  ExpectThrowsWith<std::invalid_argument>([] { ParseScaling("a1*1.05x"); }, {"not a number"});
  ExpectThrowsWith<std::invalid_argument>([] { ParseScaling("a1*inf"); }, {"not finite"});
}

}  // namespace
}  // namespace gradeflow::plants
