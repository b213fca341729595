// The one CSV reader: spreadsheet quoting, line endings, and errors that name the line.
#include "dem/io/csv_reader.h"

#include <gtest/gtest.h>

namespace dem {
namespace {

TEST(CsvReader, ReadsQuotedFieldsWithCommasQuotesAndLineBreaksAndKeepsEachRowsLine) {
  const std::string text =
      "\xEF\xBB\xBF" "a,b\r\n"
      "# a comment line\r\n"
      "1,\"x, y\"\r\n"
      "\r\n"
      "2,\"say \"\"hi\"\"\nthere\"\n"
      "3, spaced \n";
  absl::StatusOr<CsvTable> t = CsvTable::Parse(text, "t.csv", {"a", "b"}, {});
  ASSERT_TRUE(t.ok()) << t.status();
  ASSERT_EQ(t->rows().size(), 3u);
  EXPECT_EQ(t->Cell(t->rows()[0], "b"), "x, y");
  EXPECT_EQ(t->rows()[0].line, 3);
  EXPECT_EQ(t->Cell(t->rows()[1], "b"), "say \"hi\"\nthere");
  EXPECT_EQ(t->rows()[1].line, 5);
  EXPECT_EQ(t->Cell(t->rows()[2], "b"), "spaced");
  EXPECT_EQ(t->rows()[2].line, 7);
}

TEST(CsvReader, RefusesAnUnknownColumnWithDidYouMeanAndARaggedRowWithItsLine) {
  absl::StatusOr<CsvTable> unknown = CsvTable::Parse("scenaro,b\n", "t.csv", {"b"}, {"scenario"});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().message(),
            "t.csv:1: header: column 'scenaro' is unknown; columns are b, scenario; did you mean "
            "'scenario'?");
  absl::StatusOr<CsvTable> ragged = CsvTable::Parse("a,b\n1,2\n3\n", "t.csv", {"a", "b"}, {});
  ASSERT_FALSE(ragged.ok());
  EXPECT_EQ(ragged.status().message(), "t.csv:3: 1 fields where the header has 2 columns (a, b)");
  absl::StatusOr<CsvTable> open = CsvTable::Parse("a\n\"1\n", "t.csv", {"a"}, {});
  ASSERT_FALSE(open.ok());
  EXPECT_NE(open.status().message().find("t.csv:2: a quoted field is not closed"),
            std::string::npos);
  absl::StatusOr<CsvTable> missing = CsvTable::Parse("a\n1\n", "t.csv", {"a", "sd"}, {});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message(), "t.csv:1: header: column 'sd' is required (columns: a, sd)");
}

TEST(CsvReader, RefusesTextAfterAClosingQuoteAndSkipsRowsOfEmptyCells) {
  absl::StatusOr<CsvTable> after = CsvTable::Parse("a,b\n\"x\"y,1\n", "t.csv", {"a", "b"}, {});
  ASSERT_FALSE(after.ok());
  EXPECT_EQ(after.status().message().rfind("t.csv:2: text after a quoted field's closing quote", 0), 0u)
      << after.status();
  // Spaces after the closing quote are allowed; a row of empty cells is blank.
  absl::StatusOr<CsvTable> spaced = CsvTable::Parse("a,b\n\"x\"  ,1\n,\n", "t.csv", {"a", "b"}, {});
  ASSERT_TRUE(spaced.ok()) << spaced.status();
  ASSERT_EQ(spaced->rows().size(), 1u);
  EXPECT_EQ(spaced->Cell(spaced->rows()[0], "a"), "x");
}

TEST(CsvReader, WritesAFieldSoThatItReadsBack) {
  const std::string field = "Table 3, \"std\"";
  absl::StatusOr<CsvTable> t = CsvTable::Parse("a\n" + CsvField(field) + "\n", "t.csv", {"a"}, {});
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(t->Cell(t->rows()[0], "a"), field);
}

}  // namespace
}  // namespace dem
