// Implements liedyn/ident/csv_table.hpp.
#include "liedyn/ident/csv_table.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <charconv>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

#include "large_buffer.hpp"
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

// Reads lines from a stream in chunks; the view stays valid until the next
// call. The buffer holds one chunk plus the partial line carried over (a
// line longer than a chunk grows it).
class LineReader {
 public:
  explicit LineReader(std::istream& in) : in_(in), buf_(new char[kChunkBytes]), cap_(kChunkBytes) {}
  bool next(std::string_view& line) {
    for (;;) {
      const char* nl = static_cast<const char*>(std::memchr(buf_.get() + pos_, '\n', size_ - pos_));
      if (nl != nullptr) {
        line = std::string_view(buf_.get() + pos_, static_cast<std::size_t>(nl - buf_.get()) - pos_);
        pos_ = static_cast<std::size_t>(nl - buf_.get()) + 1;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        return true;
      }
      if (eof_) {
        if (pos_ >= size_) return false;
        line = std::string_view(buf_.get() + pos_, size_ - pos_);
        pos_ = size_;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        return true;
      }
      // Keep the partial line, then fill the rest of the buffer.
      const std::size_t keep = size_ - pos_;
      if (keep * 2 > cap_) {
        std::unique_ptr<char[]> bigger(new char[cap_ * 2]);
        std::memcpy(bigger.get(), buf_.get() + pos_, keep);
        buf_ = std::move(bigger);
        cap_ *= 2;
      } else {
        std::memmove(buf_.get(), buf_.get() + pos_, keep);
      }
      pos_ = 0;
      size_ = keep;
      in_.read(buf_.get() + size_, static_cast<std::streamsize>(cap_ - size_));
      size_ += static_cast<std::size_t>(in_.gcount());
      if (!in_) {
        if (in_.bad()) throw std::runtime_error("readCsvColumns: read error");
        eof_ = true;
      }
    }
  }

 private:
  std::istream& in_;
  std::unique_ptr<char[]> buf_;
  std::size_t cap_, size_ = 0, pos_ = 0;
  bool eof_ = false;
};

// Exact powers of ten, 10^0 .. 10^22: every one is a double exactly
// (10^22 = 2^22 5^22 and 5^22 < 2^53).
constexpr std::array<double, 23> kPow10 = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                           1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                           1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
constexpr std::uint64_t kTwoTo53 = std::uint64_t{1} << 53;

}  // namespace

bool parseDecimal(std::string_view s, double& out) {
  // Clinger's fast path (W. D. Clinger, "How to read floating point numbers
  // accurately", PLDI 1990): a decimal [-]ddd[.ddd] whose digits form an
  // integer m < 2^53 and that has k <= 22 fraction digits is m / 10^k, where
  // both operands are exact doubles, so one IEEE division rounds the exact
  // quotient correctly — the result std::from_chars gives. Anything else
  // (exponents, more digits, nan, inf) goes to std::from_chars.
  const char* p = s.data();
  const char* const end = p + s.size();
  bool negative = false;
  if (p != end && (*p == '-' || *p == '+')) {
    negative = *p == '-';
    ++p;
  }
  std::uint64_t m = 0;
  int digits = 0, fraction = 0;
  bool fast = p != end;
  bool seen_point = false;
  for (const char* q = p; q != end; ++q) {
    const char c = *q;
    if (c >= '0' && c <= '9') {
      if (m >= kTwoTo53 / 10) {
        fast = false;
        break;
      }
      m = m * 10 + static_cast<std::uint64_t>(c - '0');
      ++digits;
      if (seen_point) ++fraction;
    } else if (c == '.' && !seen_point) {
      seen_point = true;
    } else {
      fast = false;
      break;
    }
  }
  if (fast && digits > 0 && fraction < static_cast<int>(kPow10.size())) {
    const double v = static_cast<double>(m) / kPow10[static_cast<std::size_t>(fraction)];
    out = negative ? -v : v;
    return true;
  }
  // from_chars takes no leading '+'.
  const char* start = (s.size() > 0 && s.front() == '+') ? s.data() + 1 : s.data();
  if (start == end) return false;
  const auto r = std::from_chars(start, end, out);
  return r.ptr == end && r.ec == std::errc();
}

namespace {

// Eight ASCII digits at once (SWAR): the technique of D. Lemire's
// fast_float ("Number Parsing at a Gigabyte per Second", Software: Practice
// and Experience 51(8), 2021, section 5): the eight bytes, little endian,
// are all '0'..'9' iff each high nibble is 3 and adding 6 to each byte
// does not carry into its high nibble.
inline bool eightDigits(std::uint64_t v) {
  return ((v & 0xF0F0F0F0F0F0F0F0u) | (((v + 0x0606060606060606u) & 0xF0F0F0F0F0F0F0F0u) >> 4)) ==
         0x3333333333333333u;
}
// Their value: pairs (10 a + b), then quadruples (100 ab + cd), then the
// two halves (10^4 abcd + efgh), each step one multiply on packed lanes.
inline std::uint64_t eightDigitValue(std::uint64_t v) {
  v -= 0x3030303030303030u;  // ASCII -> 0..9 per byte
  v = (v * 10) + (v >> 8);   // bytes 0, 2, 4, 6: two-digit values
  const std::uint64_t lanes = 0x000000FF000000FFu;
  const std::uint64_t mul1 = 0x000F424000000064u;  // 100 + (10^6 << 32)
  const std::uint64_t mul2 = 0x0000271000000001u;  // 1 + (10^4 << 32)
  return (((v & lanes) * mul1) + (((v >> 16) & lanes) * mul2)) >> 32;
}

// Digits from p while they last: m = 10 m + d, eight at a time when it can.
// (m is a local, not a reference: a char pointer may alias it, and the
// compiler would store and reload it per digit.)
inline const char* digitRun(const char* p, const char* end, std::uint64_t& m_out) {
  std::uint64_t m = m_out;
  while (end - p >= 8) {
    std::uint64_t v;
    std::memcpy(&v, p, 8);
    if (!eightDigits(v)) break;
    m = m * 100000000u + eightDigitValue(v);
    p += 8;
  }
  while (p != end) {
    const unsigned d = static_cast<unsigned>(*p - '0');
    if (d >= 10u) break;
    m = m * 10 + d;
    ++p;
  }
  m_out = m;
  return p;
}

// The fast path of a kept cell: [-]digits[.digits] ended by the delimiter or
// the line's end, at most 19 digits forming m < 2^53 with k <= 22 fraction
// digits: m / 10^k (Clinger's exact case, as parseDecimal). Returns the end
// of the field, or nullptr when the cell needs the general path.
const char* fastDecimal(const char* p, const char* end, char delim, double& out) {
  bool negative = false;
  if (p != end && *p == '-') {
    negative = true;
    ++p;
  }
  std::uint64_t m = 0;  // wraps only beyond 19 digits, which are then rejected
  const char* const first = p;
  p = digitRun(p, end, m);
  std::ptrdiff_t digits = p - first, fraction = 0;
  if (p != end && *p == '.') {
    const char* const f = ++p;
    p = digitRun(p, end, m);
    fraction = p - f;
    digits += fraction;
  }
  if (digits == 0 || digits > 19 || m >= kTwoTo53 || fraction >= static_cast<std::ptrdiff_t>(kPow10.size()) ||
      (p != end && *p != delim))
    return nullptr;
  const double v = static_cast<double>(m) / kPow10[static_cast<std::size_t>(fraction)];
  out = negative ? -v : v;
  return p;
}

// The general path of a kept cell: trimmed, parsed by parseDecimal, with
// the error naming line and column; a NaN or Inf is an error unless the
// spec drops such rows (then `finite` turns false).
double parseCell(std::string_view raw, const std::string& source, std::size_t line_no, const std::string& name,
                 const CsvReadSpec& spec, bool& finite) {
  const std::string_view cell = trim(raw);
  if (cell.empty()) detail::throwInvalid(source, ": line ", line_no, ", column '", name, "': empty cell");
  double v = 0.0;
  if (!parseDecimal(cell, v)) {
    // Say which: a number beyond a double's range, or not a number.
    const std::string_view num = cell.front() == '+' ? cell.substr(1) : cell;
    const auto r = std::from_chars(num.data(), num.data() + num.size(), v);
    if (r.ec == std::errc::result_out_of_range && r.ptr == num.data() + num.size())
      detail::throwInvalid(source, ": line ", line_no, ", column '", name, "': ", quoted(cell),
                           " is out of the range of a double");
    detail::throwInvalid(source, ": line ", line_no, ", column '", name, "': ", quoted(cell), " is not a number");
  }
  if (!std::isfinite(v)) {
    if (!spec.drop_non_finite)
      detail::throwInvalid(source, ": line ", line_no, ", column '", name, "': ", quoted(cell),
                           " is not finite (ReadOptions::non_finite = kDrop drops such rows)");
    finite = false;
  }
  return v;
}

}  // namespace

CsvColumns readCsvColumns(std::istream& in, const std::string& source, const CsvReadSpec& spec) {
  CsvColumns out;
  out.names = spec.columns;
  out.columns.resize(spec.columns.size());
  // The stream's size, when it can be sought, for reserving the columns
  // (doubling growth would copy them and touch twice the memory).
  std::size_t stream_bytes = 0;
  if (const std::istream::pos_type start = in.tellg(); start != std::istream::pos_type(-1)) {
    if (in.seekg(0, std::ios::end)) {
      const std::istream::pos_type stop = in.tellg();
      if (stop != std::istream::pos_type(-1) && stop > start) stream_bytes = static_cast<std::size_t>(stop - start);
    }
    in.clear();
    in.seekg(start);
  }
  bool reserved = false;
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
    if (!reserved) {
      // Rows like the first one, plus a quarter for longer ones.
      constexpr double kRowEstimateSlack = 1.25;
      const auto estimate = static_cast<std::size_t>(
          kRowEstimateSlack * static_cast<double>(stream_bytes) / static_cast<double>(line.size() + 1));
      for (auto& c : out.columns) internal::reserveLarge(c, estimate);
      internal::reserveLarge(out.lines, estimate);
      reserved = true;
    }
    std::size_t i = 0;
    bool finite = true;
    // One pass over the line: a kept field is parsed where it stands (the
    // common case: a plain decimal ended by the delimiter), a skipped one is
    // jumped with memchr; quoted fields, spaces and anything unusual take
    // the general path through FieldSplitter-style extraction.
    const char* p = line.data();
    const char* const end = p + line.size();
    for (;;) {
      const int k = i < slot.size() ? slot[i] : -1;
      const char* stop;  // the end of this field
      if (p != end && *p == '"') {
        const char* close = static_cast<const char*>(std::memchr(p + 1, '"', static_cast<std::size_t>(end - p - 1)));
        const char* after = close == nullptr ? end : close + 1;
        stop = static_cast<const char*>(std::memchr(after, spec.delimiter, static_cast<std::size_t>(end - after)));
        if (stop == nullptr) stop = end;
        if (k >= 0) {
          const std::string_view inner(p + 1, static_cast<std::size_t>((close == nullptr ? end : close) - p - 1));
          row[static_cast<std::size_t>(k)] = parseCell(inner, source, line_no, out.header[i], spec, finite);
        }
      } else if (k >= 0) {
        double v;
        stop = fastDecimal(p, end, spec.delimiter, v);
        if (stop == nullptr) {
          stop = static_cast<const char*>(std::memchr(p, spec.delimiter, static_cast<std::size_t>(end - p)));
          if (stop == nullptr) stop = end;
          v = parseCell(std::string_view(p, static_cast<std::size_t>(stop - p)), source, line_no, out.header[i],
                        spec, finite);
        }
        row[static_cast<std::size_t>(k)] = v;
      } else {
        stop = static_cast<const char*>(std::memchr(p, spec.delimiter, static_cast<std::size_t>(end - p)));
        if (stop == nullptr) stop = end;
      }
      ++i;
      if (stop == end) break;
      p = stop + 1;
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
