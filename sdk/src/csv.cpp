#include "skygraph/csv.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "skygraph/node.hpp"

namespace skygraph {

namespace {
std::string at(const std::string& name, int line) { return name + ":" + std::to_string(line) + ": "; }
}  // namespace

CsvFile parse_csv(std::string_view text, const std::string& name) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 BOM
  CsvFile out;
  out.name = name;
  std::vector<CsvRow> records;
  CsvRow rec;
  std::string field;
  int line = 1;
  bool quoted = false, any = false;  // `any`: the record has content (a blank line has none)
  rec.line = 1;
  auto end_field = [&] { rec.fields.push_back(std::move(field)), field.clear(); };
  auto end_record = [&] {
    const bool blank = rec.fields.empty() && field.find_first_not_of(" \t") == std::string::npos;  // spaces only
    if (any && !blank) end_field(), records.push_back(std::move(rec));
    rec = CsvRow{}, field.clear(), any = false;
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
      else if (c == '"') quoted = false;
      else field += c, line += c == '\n';
      continue;
    }
    if (!any && c != '\r' && c != '\n') any = true, rec.line = line;
    if (c == '"' && field.empty()) quoted = true;
    else if (c == ',') end_field();
    else if (c == '\n') end_record(), ++line;
    else if (c == '\r') { if (i + 1 >= text.size() || text[i + 1] != '\n') end_record(), ++line; }  // old Mac line end
    else field += c;
  }
  if (quoted) throw Error(at(name, rec.line) + "a quoted field is not closed");
  end_record();
  if (records.empty()) throw Error(name + ":1: empty file, expected a header");
  out.header = std::move(records.front().fields);
  for (auto& h : out.header) {  // header names are compared trimmed: "frame, x" is a common hand edit
    const auto b = h.find_first_not_of(" \t"), e = h.find_last_not_of(" \t");
    h = b == std::string::npos ? "" : h.substr(b, e - b + 1);
  }
  for (size_t r = 1; r < records.size(); ++r) {
    auto& row = records[r];
    if (row.fields.size() > out.header.size())
      throw Error(at(name, row.line) + std::to_string(row.fields.size()) + " fields, more than the header's " +
                  std::to_string(out.header.size()));
    if (row.fields.size() < out.header.size())
      throw Error(at(name, row.line) + std::to_string(row.fields.size()) + " fields, header has " +
                  std::to_string(out.header.size()));
    out.rows.push_back(std::move(row));
  }
  return out;
}

CsvFile read_csv(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error("cannot read " + file.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_csv(ss.str(), file.string());
}

int CsvFile::column(std::string_view n) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == n) return int(i);
  return -1;
}

int CsvFile::require(std::string_view n) const {
  const int c = column(n);
  if (c < 0) throw Error(name + ":1: missing column '" + std::string(n) + "'");
  return c;
}

double CsvFile::number(const CsvRow& row, int c) const {
  const std::string& s = row.fields.at(size_t(c));
  const auto b = s.find_first_not_of(" \t");
  const char* p = b == std::string::npos ? s.c_str() + s.size() : s.c_str() + b;
  char* end = nullptr;
  const double x = std::strtod(p, &end);
  while (end && (*end == ' ' || *end == '\t')) ++end;
  if (end == p || *end != '\0' || !std::isfinite(x))
    throw Error(at(name, row.line) + "column '" + header[size_t(c)] + "': '" + s + "' is not a number");
  return x;
}

double CsvFile::number_or(const CsvRow& row, int c, double fallback) const {
  return row.fields.at(size_t(c)).find_first_not_of(" \t") == std::string::npos ? fallback : number(row, c);
}

}  // namespace skygraph
