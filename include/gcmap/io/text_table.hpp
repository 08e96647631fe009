#pragma once
// Delimited text tables with string cells (participants.tsv, effect-size CSVs): comma, tab or semicolon,
// chosen by the header line; optional double quotes around a cell; a UTF-8 BOM and CR line ends are accepted.
#include <string>
#include <string_view>
#include <vector>

namespace gcmap::io {

struct TextTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  ///< every row has header.size() cells
  /// Column index by exact (then case-insensitive) name; -1 when absent.
  int column(const std::string& name) const;
};

/// Throws IoError "NAME: line L: ..." for a row with the wrong number of cells, an empty header or an
/// unclosed quote.
TextTable parse_text_table(std::string_view bytes, const std::string& name);
TextTable read_text_table(const std::string& path);
/// Tab-separated, with a header line; cells must not hold tabs or newlines (InvalidInputError).
std::string serialize_tsv(const TextTable& table);

}  // namespace gcmap::io
