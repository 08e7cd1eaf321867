// liedyn/ident/csv_table.hpp — a streaming reader of the numeric columns of
// a CSV file.
//
// Why not a Debian CSV library: Debian has libfccp-dev (Fast C++ CSV Parser)
// and libcsv-dev. The first fixes the number of columns at compile time
// (io::CSVReader<N>), but a column map chooses columns at run time; the
// second is a C callback tokenizer that would still leave the number
// parsing and every error message to us, and adds a dependency for ~40
// lines of splitting. So the splitting is ours: the file is read in
// fixed-size chunks (memory: the chunk plus the kept columns), fields are
// split at the delimiter (double quotes around a field are removed; a
// quoted field may contain the delimiter, not a line break), and numbers
// are parsed with std::from_chars (correctly rounded, locale-free).
//
// Errors are InvalidArgument "<source>: line N, column 'c': ..." (lines
// 1-based, as an editor shows them).
#pragma once

#include <cstddef>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace liedyn::ident {

struct CsvColumns {
  std::vector<std::string> header;           ///< every column of the file
  std::vector<std::string> names;            ///< the columns asked for
  std::vector<std::vector<double>> columns;  ///< names.size() columns of kept rows
  std::vector<std::size_t> lines;            ///< the 1-based line of each kept row
  std::size_t rows_read = 0;
  std::size_t rows_dropped = 0;              ///< rows with a NaN or Inf (drop_non_finite)
  std::vector<std::size_t> dropped_lines;    ///< the first kMaxListedLines of them
};

inline constexpr std::size_t kMaxListedLines = 10;

struct CsvReadSpec {
  std::vector<std::string> columns;  ///< names to keep; each must be in the header
  char delimiter = ',';
  /// A NaN or Inf cell in a kept column drops the row (counted) instead of
  /// being an error.
  bool drop_non_finite = false;
};

/// One CSV cell as a double: the result of std::from_chars (correctly
/// rounded), with a leading '+' allowed, but short plain decimals take
/// Clinger's exact fast path (csv_table.cpp). False when `s` is not wholly
/// a number (or is out of range).
bool parseDecimal(std::string_view s, double& out);

/// The header is the first line that is neither empty nor starts with '#';
/// later empty lines and '#' lines are skipped. A column asked for that is
/// not in the header is an error naming it and listing the header; a row
/// with more or fewer fields than the header, an empty or non-numeric cell
/// in a kept column are errors naming line and column.
CsvColumns readCsvColumns(std::istream& in, const std::string& source, const CsvReadSpec& spec);

}  // namespace liedyn::ident
