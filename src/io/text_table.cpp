#include "gcmap/io/text_table.hpp"

#include <algorithm>
#include <cctype>

#include "gcmap/errors.hpp"
#include "gcmap/io/read_file.hpp"

namespace gcmap::io {
namespace {

std::vector<std::string> split_line(std::string_view line, char sep, const std::string& name, int lineno) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        cur += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        cur += c;
    } else if (c == '"' && cur.empty()) {
      quoted = true;
    } else if (c == sep) {
      cells.push_back(cur), cur.clear();
    } else {
      cur += c;
    }
  }
  if (quoted) throw IoError(name + ": line " + std::to_string(lineno) + ": unclosed quote");
  cells.push_back(cur);
  for (auto& s : cells) {
    while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.pop_back();
    size_t b = 0;
    while (b < s.size() && s[b] == ' ') ++b;
    s.erase(0, b);
  }
  return cells;
}

}  // namespace

int TextTable::column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  auto lower = [](std::string s) {
    for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  for (size_t i = 0; i < header.size(); ++i)
    if (lower(header[i]) == lower(name)) return static_cast<int>(i);
  return -1;
}

TextTable parse_text_table(std::string_view bytes, const std::string& name) {
  if (bytes.size() >= 3 && bytes.substr(0, 3) == "\xEF\xBB\xBF") bytes.remove_prefix(3);
  TextTable t;
  char sep = ',';
  int lineno = 0;
  size_t pos = 0;
  while (pos < bytes.size()) {
    size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
    if (t.header.empty()) {
      sep = line.find('\t') != std::string_view::npos  ? '\t'
            : line.find(',') != std::string_view::npos ? ','
            : line.find(';') != std::string_view::npos ? ';'
                                                       : '\t';
      t.header = split_line(line, sep, name, lineno);
      continue;
    }
    auto cells = split_line(line, sep, name, lineno);
    if (cells.size() != t.header.size())
      throw IoError(name + ": line " + std::to_string(lineno) + ": " + std::to_string(cells.size()) +
                    " cells, the header has " + std::to_string(t.header.size()));
    t.rows.push_back(std::move(cells));
  }
  if (t.header.empty()) throw IoError(name + ": empty table (no header line)");
  return t;
}

TextTable read_text_table(const std::string& path) {
  return parse_text_table(read_file_bytes(path), path);
}

std::string serialize_tsv(const TextTable& t) {
  std::string out;
  auto add_row = [&](const std::vector<std::string>& r) {
    for (size_t i = 0; i < r.size(); ++i) {
      if (r[i].find_first_of("\t\n\r") != std::string::npos)
        throw InvalidInputError("table cell '" + r[i] + "' holds a tab or a line break");
      out += r[i];
      out += i + 1 < r.size() ? '\t' : '\n';
    }
  };
  add_row(t.header);
  for (const auto& r : t.rows) add_row(r);
  return out;
}

}  // namespace gcmap::io
