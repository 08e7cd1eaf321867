// Implements liedyn/ident/csv_table.hpp.
#include "liedyn/ident/csv_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

#include "liedyn/core/error.hpp"

namespace liedyn::ident {
namespace {

// Bytes read from the stream at a time: large enough that the per-read cost
// vanishes, small enough that memory is the kept columns, not the file.
constexpr std::size_t kChunkBytes = std::size_t{1} << 20;
// The most characters of a cell quoted in a message.
constexpr std::size_t kMaxQuotedCell = 40;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::string quoted(std::string_view s) {
  std::string out = "'";
  out += s.substr(0, kMaxQuotedCell);
  out += s.size() <= kMaxQuotedCell ? "'" : "...'";
  return out;
}

// Splits one line into fields (a field in double quotes may hold the
// delimiter; its quotes are removed, "" inside is a quote character only in
// the sense that both are dropped — numbers never contain quotes).
class FieldSplitter {
 public:
  FieldSplitter(std::string_view line, char delim) : line_(line), delim_(delim) {}
  bool next(std::string_view& field) {
    if (done_) return false;
    std::string_view rest = line_.substr(pos_);
    std::size_t skip = 0;
    if (!rest.empty() && trim(rest).substr(0, 1) == "\"") {
      const std::size_t open = rest.find('"');
      const std::size_t close = rest.find('"', open + 1);
      if (close == std::string_view::npos) {
        field = rest.substr(open + 1);
        done_ = true;
        return true;
      }
      field = rest.substr(open + 1, close - open - 1);
      const std::size_t d = rest.find(delim_, close + 1);
      if (d == std::string_view::npos) {
        done_ = true;
      } else {
        pos_ += d + 1;
      }
      return true;
    }
    const void* hit = rest.empty() ? nullptr : std::memchr(rest.data(), delim_, rest.size());
    if (hit == nullptr) {
      field = rest;
      done_ = true;
    } else {
      skip = static_cast<std::size_t>(static_cast<const char*>(hit) - rest.data());
      field = rest.substr(0, skip);
      pos_ += skip + 1;
    }
    return true;
  }

 private:
  std::string_view line_;
  char delim_;
  std::size_t pos_ = 0;
  bool done_ = false;
};

// Reads lines from a stream in chunks; the view stays valid until the next call.
class LineReader {
 public:
  explicit LineReader(std::istream& in) : in_(in) {}
  bool next(std::string_view& line) {
    for (;;) {
      const std::size_t nl = buf_.find('\n', pos_);
      if (nl != std::string::npos) {
        line = std::string_view(buf_).substr(pos_, nl - pos_);
        pos_ = nl + 1;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        return true;
      }
      if (eof_) {
        if (pos_ >= buf_.size()) return false;
        line = std::string_view(buf_).substr(pos_);
        pos_ = buf_.size();
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        return true;
      }
      buf_.erase(0, pos_);
      pos_ = 0;
      const std::size_t old = buf_.size();
      buf_.resize(old + kChunkBytes);
      in_.read(buf_.data() + old, static_cast<std::streamsize>(kChunkBytes));
      buf_.resize(old + static_cast<std::size_t>(in_.gcount()));
      if (!in_) {
        if (in_.bad()) throw std::runtime_error("readCsvColumns: read error");
        eof_ = true;
      }
    }
  }

 private:
  std::istream& in_;
  std::string buf_;
  std::size_t pos_ = 0;
  bool eof_ = false;
};

}  // namespace

CsvColumns readCsvColumns(std::istream& in, const std::string& source, const CsvReadSpec& spec) {
  CsvColumns out;
  out.names = spec.columns;
  out.columns.resize(spec.columns.size());
  LineReader reader(in);
  std::string_view line;
  std::size_t line_no = 0;
  bool have_header = false;
  std::vector<int> slot;           // header index -> kept column, or -1
  std::vector<double> row(spec.columns.size());
  while (reader.next(line)) {
    ++line_no;
    if (trim(line).empty() || line.front() == '#') continue;
    FieldSplitter split(line, spec.delimiter);
    std::string_view field;
    if (!have_header) {
      while (split.next(field)) out.header.emplace_back(trim(field));
      std::unordered_map<std::string, int> index;
      for (std::size_t i = 0; i < out.header.size(); ++i) {
        if (!index.emplace(out.header[i], static_cast<int>(i)).second &&
            std::find(spec.columns.begin(), spec.columns.end(), out.header[i]) != spec.columns.end())
          detail::throwInvalid(source, ": line ", line_no, ": column '", out.header[i],
                               "' appears twice in the header");
      }
      slot.assign(out.header.size(), -1);
      for (std::size_t k = 0; k < spec.columns.size(); ++k) {
        const auto it = index.find(spec.columns[k]);
        if (it == index.end()) {
          std::string all;
          for (const std::string& h : out.header) {
            all += all.empty() ? "'" : ", '";
            all += h;
            all += '\'';
          }
          detail::throwInvalid(source, ": line ", line_no, ": no column '", spec.columns[k],
                               "' in the header (columns: ", all, ")");
        }
        if (slot[static_cast<std::size_t>(it->second)] >= 0)
          detail::throwInvalid(source, ": column '", spec.columns[k], "' is asked for twice");
        slot[static_cast<std::size_t>(it->second)] = static_cast<int>(k);
      }
      have_header = true;
      continue;
    }
    ++out.rows_read;
    std::size_t i = 0;
    bool finite = true;
    while (split.next(field)) {
      if (i < slot.size() && slot[i] >= 0) {
        std::string_view cell = trim(field);
        const std::string& name = out.header[i];
        if (cell.empty())
          detail::throwInvalid(source, ": line ", line_no, ", column '", name, "': empty cell");
        std::string_view num = cell;
        if (num.front() == '+') num.remove_prefix(1);
        double v = 0.0;
        const auto r = std::from_chars(num.data(), num.data() + num.size(), v);
        if (r.ptr != num.data() + num.size() || num.empty() ||
            (r.ec != std::errc() && r.ec != std::errc::result_out_of_range))
          detail::throwInvalid(source, ": line ", line_no, ", column '", name, "': ", quoted(cell),
                               " is not a number");
        if (r.ec == std::errc::result_out_of_range)
          detail::throwInvalid(source, ": line ", line_no, ", column '", name, "': ", quoted(cell),
                               " is out of the range of a double");
        if (!std::isfinite(v)) {
          if (!spec.drop_non_finite)
            detail::throwInvalid(source, ": line ", line_no, ", column '", name, "': ", quoted(cell),
                                 " is not finite (ReadOptions::non_finite = kDrop drops such rows)");
          finite = false;
        }
        row[static_cast<std::size_t>(slot[i])] = v;
      }
      ++i;
    }
    if (i != out.header.size())
      detail::throwInvalid(source, ": line ", line_no, ": ", i, " fields, the header has ",
                           out.header.size());
    if (!finite) {
      ++out.rows_dropped;
      if (out.dropped_lines.size() < kMaxListedLines) out.dropped_lines.push_back(line_no);
      continue;
    }
    for (std::size_t k = 0; k < row.size(); ++k) out.columns[k].push_back(row[k]);
    out.lines.push_back(line_no);
  }
  if (!have_header) detail::throwInvalid(source, ": no header line (the file is empty)");
  return out;
}

}  // namespace liedyn::ident
