#pragma once
// Comma-separated tables as a spreadsheet writes them (RFC 4180: quoted fields with
// commas, doubled quotes and line breaks; CRLF or LF; a UTF-8 byte order mark), with a
// header row naming the columns. Blank lines and lines starting with '#' are skipped.
// Errors name the file, the line, the column, the value and the rule, as YamlReader's:
//   `lab.csv:7: sd=-1 must be a number > 0`
// Measurement sets and conditions files read through it.
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace dem {

struct CsvRow {
  int64_t line = 0;  // of its first character in the file
  std::vector<std::string> cells;
};

class CsvTable {
 public:
  // `required` columns must all be in the header, `optional` ones may be; any other
  // header name is refused with a did-you-mean.
  static absl::StatusOr<CsvTable> Parse(const std::string& text, const std::string& source,
                                        const std::vector<std::string>& required,
                                        const std::vector<std::string>& optional);
  static absl::StatusOr<CsvTable> ReadFile(const std::string& path,
                                           const std::vector<std::string>& required,
                                           const std::vector<std::string>& optional);

  const std::string& source() const { return source_; }
  const std::vector<CsvRow>& rows() const { return rows_; }
  bool HasColumn(const std::string& column) const;
  // The row's cell in `column`, spaces around it trimmed; "" for an absent column.
  std::string Cell(const CsvRow& row, const std::string& column) const;

  // `source:line: column=value must be rule[; did you mean 'closest'?]`
  absl::Status MustBe(const CsvRow& row, const std::string& column, const std::string& rule,
                      const std::string& closest = "") const;
  // `source:line: message`
  absl::Status Error(const CsvRow& row, const std::string& message) const;

  // Typed cells. An empty cell is "missing" for a required value.
  absl::Status Number(const CsvRow& row, const std::string& column, double* out) const;
  absl::Status PositiveNumber(const CsvRow& row, const std::string& column, double* out) const;
  absl::Status Integer(const CsvRow& row, const std::string& column, int64_t lo, int64_t hi,
                       int64_t* out) const;

 private:
  std::string source_;
  std::vector<std::string> header_;
  std::vector<CsvRow> rows_;
};

// One field for a CSV line: quoted when it holds a comma, a quote or a line break.
std::string CsvField(const std::string& text);

}  // namespace dem
