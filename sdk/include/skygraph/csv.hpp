// Reading CSV as any CSV reader does (RFC 4180, and what spreadsheets and Python's csv
// module write): LF or CRLF line ends, a UTF-8 byte-order mark, quoted fields (commas,
// line breaks and "" inside quotes), blank lines skipped. Errors name file:line and column.
//
//   const sg::CsvFile t = sg::read_csv("truth.csv");
//   const int x = t.require("head_x");                       // "truth.csv:1: missing column 'head_x'"
//   for (const auto& row : t.rows) double v = t.number(row, x);  // "truth.csv:7: column 'head_x': ..."
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace skygraph {

struct CsvRow {
  int line = 0;  // where the record starts in the file (1 = the header)
  std::vector<std::string> fields;
};

struct CsvFile {
  std::string name;  // for messages
  std::vector<std::string> header;
  std::vector<CsvRow> rows;

  int column(std::string_view name) const;   // -1 when absent
  int require(std::string_view name) const;  // throws Error naming the file and the column
  // The field as a finite number; an empty field or text throws Error with file:line and column.
  double number(const CsvRow& row, int column) const;
  // An empty field gives `fallback` instead.
  double number_or(const CsvRow& row, int column, double fallback) const;
};

// Every record of `text`; throws Error("name:line: ...") for an unterminated quote or a row
// with more fields than the header (fewer is refused too: a row cut short is not data).
CsvFile parse_csv(std::string_view text, const std::string& name);
CsvFile read_csv(const std::filesystem::path& file);  // "cannot read FILE" when it cannot be opened

}  // namespace skygraph
