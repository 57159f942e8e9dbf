#include <gtest/gtest.h>

#include "common/error.h"
#include "io/table_reader.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace io_table_reader_test {

using namespace pebbledem;

TEST(TableReader, ParsesCommaSeparatedWithLineNumbers) {
  const auto table = io::parse_table("# comment\na,b\n1,2\n\n3,4.5\n", "t.csv");
  ASSERT_EQ(table.columns.size(), 2u);
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_EQ(table.rows[1].line, 5u);
  EXPECT_DOUBLE_EQ(table.number(table.rows[1], 1), 4.5);
}

TEST(TableReader, DetectsTabs) {
  const auto table = io::parse_table("x\ty\n1\t2\n", "t.tsv");
  EXPECT_EQ(table.columns[1], "y");
}

TEST(TableReader, RaggedRowNamesFileAndLine) {
  try {
    io::parse_table("a,b\n1,2\n3\n", "bad.csv");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "bad.csv:3: expected 2 cells, found 1");
  }
}

TEST(TableReader, NonNumericCellNamesColumn) {
  const auto table = io::parse_table("a,b\n1,x\n", "bad.csv");
  try {
    table.number(table.rows[0], 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "bad.csv:2: column 'b': expected a finite number, got 'x'");
  }
}

TEST(TableReader, MissingColumnListsHeader) {
  const auto table = io::parse_table("a,b\n1,2\n", "t.csv");
  EXPECT_THROW(table.require_column("c"), InputError);
}

TEST(ParseDouble, RejectsNanInfAndTrailingGarbage) {
  EXPECT_FALSE(io::parse_double("nan"));
  EXPECT_FALSE(io::parse_double("inf"));
  EXPECT_FALSE(io::parse_double("1.5x"));
  EXPECT_FALSE(io::parse_double(""));
  EXPECT_DOUBLE_EQ(*io::parse_double(" 2.5e-3 "), 2.5e-3);
  EXPECT_DOUBLE_EQ(*io::parse_double("0,25", true), 0.25);
  EXPECT_FALSE(io::parse_double("0,25", false));
}

}  // namespace io_table_reader_test
}  // namespace
