// The Modbus map (io/modbus_map.h): every encoding and word order through the codec, the
// checks of a map that does not fit, the requests a group's reads are merged into, and the
// tags a client map declares.

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "io/modbus_map.h"
#include "tags/tag_table.h"

namespace gradeflow::io {
namespace {

using nlohmann::json;

Point MakePoint(Encoding e, WordOrder o = WordOrder::kHighFirst, double scale = 1, double offset = 0) {
  Point p;
  p.tag = "t";
  p.encoding = e;
  p.order = o;
  p.scale = scale;
  p.offset = offset;
  return p;
}

TEST(ModbusCodec, EveryEncodingRoundTrips) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> U(-1, 1);
  struct Case {
    Encoding e;
    double lo, hi;
    bool integer;
  };
  const Case cases[] = {{Encoding::kUint16, 0, 65535, true},          {Encoding::kInt16, -32768, 32767, true},
                        {Encoding::kUint32, 0, 4294967295.0, true},   {Encoding::kInt32, -2147483648.0, 2147483647.0, true},
                        {Encoding::kFloat32, -1e30, 1e30, false}};
  for (const Case& c : cases) {
    for (WordOrder o : {WordOrder::kHighFirst, WordOrder::kLowFirst}) {
      for (double scale : {1.0, 0.01, -2.5}) {
        const Point p = MakePoint(c.e, o, scale, 3);
        for (double raw : {c.lo, c.hi, 0.0, std::round(c.lo + (c.hi - c.lo) * (0.5 + 0.5 * U(gen)))}) {
          const double v = raw * scale + 3;
          std::uint16_t r[2] = {0, 0};
          std::string why;
          ASSERT_TRUE(EncodeRegisters(p, v, r, &why)) << EncodingName(c.e) << " " << v << ": " << why;
          const double back = DecodeRegisters(p, r);
          if (c.integer)
            EXPECT_NEAR(back, v, 1e-9 * (1 + std::abs(v))) << EncodingName(c.e) << " raw " << raw;
          else
            EXPECT_NEAR(back, v, 1e-7 * (1 + std::abs(v))) << EncodingName(c.e) << " raw " << raw;
        }
      }
    }
  }
}

TEST(ModbusCodec, KnownBitPatternsAndWordOrder) {
  std::uint16_t r[2];
  std::string why;
  ASSERT_TRUE(EncodeRegisters(MakePoint(Encoding::kFloat32), 1.0, r, &why));
  EXPECT_EQ(r[0], 0x3F80);  // IEEE 754 1.0f = 0x3F800000, high word first
  EXPECT_EQ(r[1], 0x0000);
  ASSERT_TRUE(EncodeRegisters(MakePoint(Encoding::kFloat32, WordOrder::kLowFirst), 1.0, r, &why));
  EXPECT_EQ(r[0], 0x0000);
  EXPECT_EQ(r[1], 0x3F80);
  ASSERT_TRUE(EncodeRegisters(MakePoint(Encoding::kInt16), -2, r, &why));
  EXPECT_EQ(r[0], 0xFFFE);
  ASSERT_TRUE(EncodeRegisters(MakePoint(Encoding::kInt32), -2, r, &why));
  EXPECT_EQ(r[0], 0xFFFF);
  EXPECT_EQ(r[1], 0xFFFE);
  ASSERT_TRUE(EncodeRegisters(MakePoint(Encoding::kUint32, WordOrder::kHighFirst, 0.1), 6553.7, r, &why));
  EXPECT_EQ(r[0], 0x0001);  // 65537 = 0x00010001
  EXPECT_EQ(r[1], 0x0001);
  const std::uint16_t in[2] = {0xC2C8, 0x0000};  // -100.0f
  EXPECT_EQ(DecodeRegisters(MakePoint(Encoding::kFloat32), in), -100.0);
  EXPECT_EQ(DecodeRegisters(MakePoint(Encoding::kInt16, WordOrder::kHighFirst, 0.5, 10), in), -15672 * 0.5 + 10);
}

TEST(ModbusCodec, WhatDoesNotFitIsRefusedWithTheReason) {
  std::uint16_t r[2];
  std::string why;
  EXPECT_FALSE(EncodeRegisters(MakePoint(Encoding::kUint16), -1, r, &why));
  EXPECT_NE(why.find("does not fit a uint16"), std::string::npos) << why;
  EXPECT_FALSE(EncodeRegisters(MakePoint(Encoding::kInt16, WordOrder::kHighFirst, 0.01), 400, r, &why));  // raw 40000
  EXPECT_FALSE(EncodeRegisters(MakePoint(Encoding::kFloat32), std::nan(""), r, &why));
  EXPECT_NE(why.find("not a finite number"), std::string::npos) << why;
  Point bounded = MakePoint(Encoding::kFloat32);
  bounded.min = 0;
  bounded.max = 20;
  EXPECT_FALSE(EncodeRegisters(bounded, 20.5, r, &why));
  EXPECT_NE(why.find("outside [0, 20]"), std::string::npos) << why;
  EXPECT_TRUE(EncodeRegisters(bounded, 20, r, &why));
  // A device shows what it has: saturated, not refused.
  EncodeSaturated(MakePoint(Encoding::kUint16), -5, r);
  EXPECT_EQ(r[0], 0);
  EncodeSaturated(MakePoint(Encoding::kUint16), 1e9, r);
  EXPECT_EQ(r[0], 65535);
}

json ClientMap(json points) {
  return {{"device", {{"host", "127.0.0.1"}, {"port", 1502}}}, {"groups", {{{"name", "g"}, {"period_ms", 100}, {"points", points}}}}};
}

std::vector<std::string> Errors(const json& j, MapRole role = MapRole::kClient) {
  ModbusMap m;
  std::vector<std::string> errors;
  EXPECT_FALSE(ParseModbusMap(j, role, "m.json", &m, &errors));
  return errors;
}

bool Has(const std::vector<std::string>& errors, const std::string& part) {
  for (const auto& e : errors)
    if (e.find(part) != std::string::npos) return true;
  return false;
}

TEST(ModbusMap, ProblemsAreNamedWithTheirPlace) {
  auto e = Errors(ClientMap({{{"tag", "a"}, {"table", "holding"}, {"address", 0}, {"type", "float32"}},
                             {{"tag", "b"}, {"table", "holding"}, {"address", 1}}}));
  EXPECT_TRUE(Has(e, "m.json: groups[0].points[1] (b): holding 1 is used already, by m.json: groups[0].points[0] (a)")) << e[0];
  e = Errors(ClientMap({{{"tag", "a"}, {"table", "input"}, {"address", 0}, {"access", "write"}}}));
  EXPECT_TRUE(Has(e, "an input register cannot be written over Modbus")) << e[0];
  e = Errors(ClientMap({{{"tag", "a"}, {"table", "holding"}, {"address", 0}, {"type", "bool"}}}));
  EXPECT_TRUE(Has(e, "a bool is a coil or a discrete input")) << e[0];
  e = Errors(ClientMap({{{"tag", "a"}, {"table", "coil"}, {"address", 0}, {"type", "int16"}}}));
  EXPECT_TRUE(Has(e, "a coil holds one bit")) << e[0];
  e = Errors(ClientMap({{{"tag", "a"}, {"table", "registers"}, {"address", 70000}, {"scale", 0}, {"colour", 1}}}));
  EXPECT_TRUE(Has(e, "unknown table \"registers\""));
  EXPECT_TRUE(Has(e, "\"address\" must be an integer from 0 to 65535 (is 70000)"));
  EXPECT_TRUE(Has(e, "\"scale\" must not be 0"));
  EXPECT_TRUE(Has(e, "unknown field \"colour\""));
  e = Errors(ClientMap({{{"tag", "a"}, {"table", "holding"}, {"address", 0}}, {{"tag", "a"}, {"table", "holding"}, {"address", 5}}}));
  EXPECT_TRUE(Has(e, "tag a is mapped already"));
  e = Errors(ClientMap({{{"tag", "a"}, {"table", "holding"}, {"address", 65535}, {"type", "float32"}}}));
  EXPECT_TRUE(Has(e, "runs past address 65535"));
  e = Errors(json{{"groups", json::array()}});
  EXPECT_TRUE(Has(e, "\"device\""));
  EXPECT_TRUE(Has(e, "\"groups\""));
  e = Errors(json{{"points", json::array()}}, MapRole::kServer);
  EXPECT_TRUE(Has(e, "\"points\" (the tags the server exposes) is missing or empty"));
}

TEST(ModbusMap, ReadsAreMergedIntoRequestsPerTable) {
  json pts = json::array();
  for (int i = 0; i < 10; ++i) pts.push_back({{"tag", "h" + std::to_string(i)}, {"table", "holding"}, {"address", 2 * i}, {"type", "float32"}});
  pts.push_back({{"tag", "far"}, {"table", "holding"}, {"address", 1000}});
  pts.push_back({{"tag", "w"}, {"table", "holding"}, {"address", 500}, {"access", "write"}});
  for (int i = 0; i < 3; ++i) pts.push_back({{"tag", "c" + std::to_string(i)}, {"table", "discrete"}, {"address", i}});
  ModbusMap m;
  std::vector<std::string> errors;
  ASSERT_TRUE(ParseModbusMap(ClientMap(pts), MapRole::kClient, "m.json", &m, &errors)) << errors[0];
  ASSERT_EQ(m.groups.size(), 1u);
  const auto& reads = m.groups[0].reads;
  ASSERT_EQ(reads.size(), 3u);  // holding 0–19, holding 1000, discrete 0–2 (the written one is not read)
  int holding = 0;
  for (const auto& b : reads) {
    if (b.table == Table::kHoldingRegister && b.address == 0) {
      EXPECT_EQ(b.count, 20);
      ++holding;
    }
    if (b.table == Table::kHoldingRegister && b.address == 1000) {
      EXPECT_EQ(b.count, 1);
      ++holding;
    }
    if (b.table == Table::kDiscreteInput) {
      EXPECT_EQ(b.count, 3);
    }
  }
  EXPECT_EQ(holding, 2);
}

TEST(ModbusMap, AClientMapDeclaresItsTagsAndAServerMapIsCheckedAgainstThePlants) {
  ModbusMap m;
  std::vector<std::string> errors;
  ASSERT_TRUE(ParseModbusMap(ClientMap({{{"tag", "x1"}, {"table", "input"}, {"address", 0}, {"type", "float32"}, {"unit", "cm"}, {"min", 0}, {"max", 20}},
                                        {{"tag", "sp"}, {"table", "holding"}, {"address", 0}, {"type", "float32"}, {"access", "write"}},
                                        {{"tag", "run"}, {"table", "coil"}, {"address", 0}, {"access", "read-write"}}}),
                             MapRole::kClient, "m.json", &m, &errors));
  tags::TagTable t;
  ASSERT_TRUE(DeclareTags(m, &t, &errors));
  const auto x1 = t.Find("x1");
  ASSERT_TRUE(x1);
  EXPECT_EQ(t.info(*x1).unit, "cm");
  EXPECT_EQ(*t.info(*x1).max, 20);
  EXPECT_EQ(t.read_only(*x1), "is read from the device");
  EXPECT_EQ(t.quality(*x1), tags::Quality::kBad) << "bad until the first poll";
  EXPECT_TRUE(t.read_only(*t.Find("sp")).empty());
  EXPECT_EQ(t.info(*t.Find("run")).type, ValueType::kBool);
  EXPECT_FALSE(DeclareTags(m, &t, &errors)) << "declared twice";

  ModbusMap s;
  ASSERT_TRUE(ParseModbusMap(json{{"points", {{{"tag", "x1"}, {"table", "input"}, {"address", 0}, {"type", "int16"}, {"scale", 0.001}},
                                              {{"tag", "sp"}, {"table", "holding"}, {"address", 0}, {"access", "read-write"}},
                                              {{"tag", "nope"}, {"table", "holding"}, {"address", 5}}}}},
                             MapRole::kServer, "s.json", &s, &errors));
  tags::TagTable plant;
  plant.Declare({"x1", ValueType::kReal, "cm", "", 0.0, 40.0, 0});  // 40 / 0.001 > 32767
  plant.SetReadOnly(*plant.Find("x1"), "is measured by the plant");
  const auto sp = plant.Declare({"sp", ValueType::kReal, "", "", {}, {}, 0});
  plant.SetReadOnly(sp, "is measured by the plant");
  errors.clear();
  EXPECT_FALSE(CheckAgainstTable(s, plant, &errors));
  EXPECT_TRUE(Has(errors, "s.json: points[0] (x1): tag x1's range [0, 40] does not fit a int16 with scale 0.001"));
  EXPECT_TRUE(Has(errors, "tag sp is measured by the plant: it cannot be written over Modbus"));
  EXPECT_TRUE(Has(errors, "the plant has no tag nope"));
}

TEST(ModbusMap, TheExampleMapsParse) {
  ModbusMap c, s;
  std::vector<std::string> errors;
  EXPECT_TRUE(LoadModbusMap(std::string(GRADEFLOW_SOURCE_DIR) + "/examples/io/quadtank-client.json", MapRole::kClient, &c, &errors))
      << (errors.empty() ? "" : errors[0]);
  EXPECT_TRUE(LoadModbusMap(std::string(GRADEFLOW_SOURCE_DIR) + "/examples/io/quadtank-device.json", MapRole::kServer, &s, &errors))
      << (errors.empty() ? "" : errors[0]);
  EXPECT_EQ(c.points.size(), s.points.size());
}

}  // namespace
}  // namespace gradeflow::io
