#include "dem/io/csv_reader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "absl/strings/str_format.h"
#include "dem/model_spec.h"

namespace dem {
namespace {

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// Splits the text into records of fields, each with the line it starts on.
absl::StatusOr<std::vector<CsvRow>> Records(const std::string& text, const std::string& source) {
  std::vector<CsvRow> out;
  size_t i = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  int64_t line = 1;
  while (i < text.size()) {
    CsvRow row;
    row.line = line;
    std::string field;
    bool quoted = false, was_quoted = false;
    int64_t quote_line = line;
    for (; i < text.size(); ++i) {
      const char c = text[i];
      if (quoted) {
        if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else if (c == '"') {
          quoted = false;
          // Only spaces may stand between a closing quote and the field's end.
          size_t next = i + 1;
          while (next < text.size() && (text[next] == ' ' || text[next] == '\t')) ++next;
          if (next < text.size() && text[next] != ',' && text[next] != '\n' &&
              text[next] != '\r') {
            return absl::InvalidArgumentError(absl::StrFormat(
                "%s:%d: text after a quoted field's closing quote (a quote inside a field is "
                "written twice: \"\")",
                source, line));
          }
          i = next - 1;
        } else {
          if (c == '\n') ++line;
          field += c;
        }
      } else if (c == '"' && Trim(field).empty()) {
        quoted = was_quoted = true;
        quote_line = line;
        field.clear();
      } else if (c == ',') {
        row.cells.push_back(was_quoted ? field : Trim(field));
        field.clear();
        was_quoted = false;
      } else if (c == '\n' || c == '\r') {
        if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
        ++i;
        ++line;
        break;
      } else {
        field += c;
      }
    }
    if (quoted) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s:%d: a quoted field is not closed (a \" without its closing \")", source, quote_line));
    }
    row.cells.push_back(was_quoted ? field : Trim(field));
    // A row of empty cells (",,,," as spreadsheets write below a table) is blank too.
    const bool blank = !was_quoted && std::all_of(row.cells.begin(), row.cells.end(),
                                                  [](const std::string& c) { return c.empty(); });
    const bool comment = !row.cells.empty() && !row.cells[0].empty() && row.cells[0][0] == '#';
    if (!blank && !comment) out.push_back(std::move(row));
  }
  return out;
}

}  // namespace

absl::StatusOr<CsvTable> CsvTable::Parse(const std::string& text, const std::string& source,
                                         const std::vector<std::string>& required,
                                         const std::vector<std::string>& optional) {
  absl::StatusOr<std::vector<CsvRow>> records = Records(text, source);
  if (!records.ok()) return records.status();
  CsvTable table;
  table.source_ = source;
  if (records->empty()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s:1: no header row; the first line must name the columns: %s", source,
        JoinNames(required)));
  }
  const CsvRow& header = records->front();
  std::vector<std::string> allowed = required;
  allowed.insert(allowed.end(), optional.begin(), optional.end());
  for (const std::string& name : header.cells) {
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      const std::string closest = ClosestName(name, allowed);
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s:%d: header: column '%s' is unknown; columns are %s%s", source, header.line, name,
          JoinNames(allowed),
          closest.empty() ? "" : absl::StrFormat("; did you mean '%s'?", closest)));
    }
    if (std::count(header.cells.begin(), header.cells.end(), name) > 1) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s:%d: header: column '%s' is given twice", source, header.line, name));
    }
  }
  for (const std::string& name : required) {
    if (std::find(header.cells.begin(), header.cells.end(), name) == header.cells.end()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s:%d: header: column '%s' is required (columns: %s)", source, header.line, name,
          JoinNames(allowed)));
    }
  }
  table.header_ = header.cells;
  for (size_t k = 1; k < records->size(); ++k) {
    CsvRow row = (*records)[k];
    if (row.cells.size() != table.header_.size()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s:%d: %d fields where the header has %d columns (%s)", source, row.line,
          row.cells.size(), table.header_.size(), JoinNames(table.header_)));
    }
    table.rows_.push_back(std::move(row));
  }
  return table;
}

absl::StatusOr<CsvTable> CsvTable::ReadFile(const std::string& path,
                                            const std::vector<std::string>& required,
                                            const std::vector<std::string>& optional) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrFormat("%s: cannot read the file", path));
  std::stringstream text;
  text << in.rdbuf();
  return Parse(text.str(), path, required, optional);
}

bool CsvTable::HasColumn(const std::string& column) const {
  return std::find(header_.begin(), header_.end(), column) != header_.end();
}

std::string CsvTable::Cell(const CsvRow& row, const std::string& column) const {
  const auto it = std::find(header_.begin(), header_.end(), column);
  if (it == header_.end()) return "";
  return row.cells[static_cast<size_t>(it - header_.begin())];
}

absl::Status CsvTable::MustBe(const CsvRow& row, const std::string& column,
                              const std::string& rule, const std::string& closest) const {
  return absl::InvalidArgumentError(
      absl::StrFormat("%s:%d: %s=%s must be %s%s", source_, row.line, column, Cell(row, column),
                      rule, closest.empty() ? "" : absl::StrFormat("; did you mean '%s'?", closest)));
}

absl::Status CsvTable::Error(const CsvRow& row, const std::string& message) const {
  return absl::InvalidArgumentError(absl::StrFormat("%s:%d: %s", source_, row.line, message));
}

absl::Status CsvTable::Number(const CsvRow& row, const std::string& column, double* out) const {
  const std::string text = Cell(row, column);
  if (text.empty()) return Error(row, column + ": missing (a number is required)");
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) {
    return MustBe(row, column, "a finite number");
  }
  *out = v;
  return absl::OkStatus();
}

absl::Status CsvTable::PositiveNumber(const CsvRow& row, const std::string& column,
                                      double* out) const {
  if (absl::Status s = Number(row, column, out); !s.ok()) return s;
  if (!(*out > 0.0)) return MustBe(row, column, "a number > 0");
  return absl::OkStatus();
}

absl::Status CsvTable::Integer(const CsvRow& row, const std::string& column, int64_t lo,
                               int64_t hi, int64_t* out) const {
  const std::string text = Cell(row, column);
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || v < lo || v > hi) {
    return MustBe(row, column, absl::StrFormat("an integer in [%d, %d]", lo, hi));
  }
  *out = v;
  return absl::OkStatus();
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace dem
