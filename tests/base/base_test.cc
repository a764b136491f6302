// The bottom layer (base/): names, the number formatter every library uses, whole files read
// and written atomically, the tag catalog.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>

#include "base/file.h"
#include "base/text.h"
#include "base/value_type.h"

namespace gradeflow {
namespace {

namespace fs = std::filesystem;

TEST(TextTest, Names) {
  EXPECT_TRUE(IsIdentifier("Grade_A"));
  EXPECT_TRUE(IsIdentifier("_x1"));
  EXPECT_FALSE(IsIdentifier("1x"));
  EXPECT_FALSE(IsIdentifier(""));
  EXPECT_FALSE(IsIdentifier("a.b"));
  EXPECT_TRUE(IsTagName("LC1.sp"));
  EXPECT_FALSE(IsTagName("LC1."));
  EXPECT_FALSE(IsTagName(".sp"));
  EXPECT_EQ(JoinNames({"a", "b", "c"}), "a, b, c");
  double v = 0;
  EXPECT_TRUE(ParseNumber("+2.5", &v));
  EXPECT_EQ(v, 2.5);
  EXPECT_FALSE(ParseNumber("2.5x", &v));
  EXPECT_FALSE(ParseNumber("inf", &v));
}

// FormatExact is the shortest text that reads back as the same double.
TEST(TextTest, FormatExactReadsBackTheSameDouble) {
  for (double v : {0.1, 1.0 / 3, 3.0, -2.5e-300, 1e300, 123456789.125, std::nextafter(1.0, 2.0)}) {
    const std::string s = FormatExact(v);
    EXPECT_EQ(std::stod(s), v) << s;
  }
  EXPECT_EQ(FormatExact(0.1), "0.1");
  EXPECT_EQ(FormatExact(3), "3");
  EXPECT_EQ(FormatExact(1e300), "1e+300");
}

// The others are printf's, one formatter for every library's messages and trends.
TEST(TextTest, SignificantFixedAndScientificAreThoseOfPrintf) {
  for (double v : {0.0, 1.0 / 3, -2.75, 12345.678, 1e-7, 6.02e23}) {
    char buf[400];
    for (int d : {1, 3, 6, 10, 17}) {
      std::snprintf(buf, sizeof buf, "%.*g", d, v);
      EXPECT_EQ(FormatSignificant(v, d), buf);
      std::snprintf(buf, sizeof buf, "%.*f", d, v);
      EXPECT_EQ(FormatFixed(v, d), buf);
      std::snprintf(buf, sizeof buf, "%.*e", d, v);
      EXPECT_EQ(FormatScientific(v, d), buf);
    }
  }
  EXPECT_EQ(FormatSignificant(1.0 / 3, 3), "0.333");
  EXPECT_EQ(FormatFixed(2.5, 2), "2.50");
  EXPECT_EQ(FormatFixed(1e308, 0).size(), 309u);  // no truncation of the widest %f
}

class FileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("gradeflow-base-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, ec);
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

// Values for people: rounded as written, half away from zero, no trailing zeros, no "-0".
TEST(TextTest, ResolvedValuesRoundAsWritten) {
  EXPECT_EQ(ResolutionFor(0, 20, false), 0.01);
  EXPECT_EQ(ResolutionFor(0, 10, false), 0.01);
  EXPECT_EQ(ResolutionFor(0, 1000, false), 1);
  EXPECT_EQ(ResolutionFor(0, 2e5, false), 1) << "never coarser than 1";
  EXPECT_EQ(ResolutionFor(0, 1, true), 1);
  EXPECT_EQ(ResolutionFor(-INFINITY, 5, false), 0);
  EXPECT_EQ(FormatResolved(4.5459265662403236e-18, 0.01), "0");
  EXPECT_EQ(FormatResolved(-4.5e-18, 0.01), "0");
  EXPECT_EQ(FormatResolved(0.4090655889067787, 0.01), "0.41");
  EXPECT_EQ(FormatResolved(7, 0.01), "7");
  EXPECT_EQ(FormatResolved(12.5, 0.01), "12.5");
  EXPECT_EQ(FormatResolved(0.15, 0.1), "0.2");
  EXPECT_EQ(FormatResolved(0.35, 0.1), "0.4");
  EXPECT_EQ(FormatResolved(1.45, 0.1), "1.5");
  EXPECT_EQ(FormatResolved(9.995, 0.01), "10");
  EXPECT_EQ(FormatResolved(2.675, 0.01), "2.68");
  EXPECT_EQ(FormatResolved(-2.675, 0.01), "-2.68");
  EXPECT_EQ(FormatResolved(999.96, 0.1), "1000");
  EXPECT_EQ(FormatResolved(12345, 1), "12345");
  EXPECT_EQ(FormatResolved(14.226547, 1), "14");
  EXPECT_EQ(FormatResolved(1e300, 0.01).size(), 301u) << "a huge value is written out, not inf";
  EXPECT_EQ(FormatResolved(2.5, 0), "2.5");
  EXPECT_EQ(FormatResolved(NAN, 0.01), "nan");
}

TEST_F(FileTest, WriteAtomicallyReplacesAndLeavesNoTemporary) {
  const std::string path = (dir_ / "index.json").string();
  std::string why, text;
  ASSERT_TRUE(WriteFileAtomically(path, "first\n", &why)) << why;
  ASSERT_TRUE(ReadTextFile(path, &text, &why)) << why;
  EXPECT_EQ(text, "first\n");
  ASSERT_TRUE(WriteFileAtomically(path, std::string(200000, 'x'), &why)) << why;
  ASSERT_TRUE(ReadTextFile(path, &text, &why)) << why;
  EXPECT_EQ(text.size(), 200000u);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(FileTest, AFailedWriteNamesTheFileAndLeavesTheOldOne) {
  const std::string path = (dir_ / "chart.xml").string();
  std::string why, text;
  ASSERT_TRUE(WriteFileAtomically(path, "old", &why)) << why;
  // A folder where the file should go: it cannot be replaced, and nothing is left behind.
  const std::string folder = (dir_ / "folder").string();
  fs::create_directories(folder + "/inside");
  EXPECT_FALSE(WriteFileAtomically(folder, "new", &why));
  EXPECT_NE(why.find(folder), std::string::npos) << why;
  EXPECT_TRUE(fs::is_directory(folder));
  EXPECT_FALSE(fs::exists(folder + ".tmp"));
  // A folder that does not exist.
  EXPECT_FALSE(WriteFileAtomically((dir_ / "no" / "such.xml").string(), "new", &why));
  EXPECT_NE(why.find("no such file or directory"), std::string::npos) << why;
  // Unwritable (when not root, who may write anyway).
  if (::geteuid() != 0) {
    fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_FALSE(WriteFileAtomically(path, "new", &why));
    EXPECT_NE(why.find("permission denied"), std::string::npos) << why;
    fs::permissions(dir_, fs::perms::owner_all);
  }
  ASSERT_TRUE(ReadTextFile(path, &text, &why)) << why;
  EXPECT_EQ(text, "old");
}

TEST_F(FileTest, ReadRefusesWhatIsNotARegularFile) {
  std::string text, why;
  EXPECT_FALSE(ReadTextFile(dir_.string(), &text, &why));
  EXPECT_EQ(why, "is a directory");
  EXPECT_FALSE(ReadTextFile((dir_ / "missing").string(), &text, &why));
  EXPECT_EQ(why, "no such file or directory");
  const std::string fifo = (dir_ / "pipe").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_FALSE(ReadTextFile(fifo, &text, &why));  // without waiting for a writer
  EXPECT_EQ(why, "is a FIFO (named pipe), not a file");
}

TEST(ValueTypeTest, NamesAndCatalog) {
  EXPECT_STREQ(ValueTypeName(ValueType::kReal), "real");
  EXPECT_STREQ(ValueTypeName(ValueType::kInt), "int");
  EXPECT_STREQ(ValueTypeName(ValueType::kBool), "bool");
  TagCatalog c;
  c.tags.push_back({"LC1.sp", ValueType::kReal, "cm", false, ""});
  c.tags.push_back({"x1", ValueType::kReal, "cm", true, "is measured by the plant"});
  ASSERT_NE(c.Find("x1"), nullptr);
  EXPECT_TRUE(c.Find("x1")->read_only);
  EXPECT_EQ(c.Find("x9"), nullptr);
}

}  // namespace
}  // namespace gradeflow
