#include "aviary/util/csv.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

using ::testing::HasSubstr;

using testing::ErrorOf;

TEST(Csv, ReadsTypedFieldsSkippingCommentsAndBlankLines) {
  auto csv = CsvReader::FromText("# a comment\nid,x, name\n\n1, 2.5,a\n# more\n2,-1e-3,b\r\n",
                                 "t.csv", {"id", "x"});
  const int id = csv.Column("id"), x = csv.Column("x"), name = csv.Column("name");
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.line(), 4);
  EXPECT_EQ(csv.Int(id), 1);
  EXPECT_DOUBLE_EQ(csv.Double(x), 2.5);
  EXPECT_EQ(csv.Text(name), "a");
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.line(), 6);
  EXPECT_DOUBLE_EQ(csv.Double(x), -1e-3);
  EXPECT_EQ(csv.Text(name), "b");
  EXPECT_FALSE(csv.Next());
}

TEST(Csv, ErrorsNameFileLineAndColumn) {
  EXPECT_THAT(ErrorOf([] { CsvReader::FromText("", "e.csv", {}); }), HasSubstr("e.csv: empty"));
  EXPECT_THAT(ErrorOf([] { CsvReader::FromText("a,b\n", "m.csv", {"c"}); }),
              HasSubstr("m.csv:1: missing column 'c'"));
  EXPECT_THAT(ErrorOf([] { CsvReader::FromText("a,a\n", "d.csv", {}); }),
              HasSubstr("column 'a' appears twice"));
  auto csv = CsvReader::FromText("a,b\n1,2\n1,x\n1,nan\n1\n3.5,1\n", "r.csv", {"a", "b"});
  ASSERT_TRUE(csv.Next());
  ASSERT_TRUE(csv.Next());
  EXPECT_THAT(ErrorOf([&] { csv.Double(1); }), HasSubstr("r.csv:3: column 'b': 'x' is not a number"));
  ASSERT_TRUE(csv.Next());
  EXPECT_THAT(ErrorOf([&] { csv.Double(1); }), HasSubstr("r.csv:4: column 'b': nan is not a finite"));
  EXPECT_TRUE(std::isnan(csv.Double(1, /*allow_non_finite=*/true)));
  EXPECT_THAT(ErrorOf([&] { csv.Next(); }), HasSubstr("r.csv:5: 1 fields, but the header has 2"));
  ASSERT_TRUE(csv.Next());
  EXPECT_THAT(ErrorOf([&] { csv.Int(0); }), HasSubstr("'3.5' is not an integer"));
}

TEST(Csv, NumbersRoundTrip) {
  for (double v : {0.1, 1.0 / 3.0, -2.5e-17, 6.0}) {
    auto csv = CsvReader::FromText("v\n" + CsvNumber(v) + "\n", "n.csv", {"v"});
    ASSERT_TRUE(csv.Next());
    EXPECT_EQ(csv.Double(0), v);
  }
}

}  // namespace
}  // namespace aviary
