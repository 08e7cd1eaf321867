// FlightLog's CSV writer and reader (docs/log-format.md): bit-exact lossless
// round trip, the documented 12-digit default, every malformed-input error
// naming its line and column, and the atomic file writer.
#include "liedyn/quad/flight_log.hpp"

#include <stdlib.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "liedyn/core/error.hpp"
#include "support/numerics.hpp"

namespace liedyn::quad {
namespace {

using ::testing::HasSubstr;
using test::messageOf;

// A log whose values exercise the formatting: magnitudes over 24 decades,
// negative zero, the smallest subnormal, and 1/3-like values with all 17
// digits significant.
FlightLog awkwardLog(int n_rows) {
  std::mt19937_64 rng(20240611);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> decade(-12.0, 12.0);
  const auto value = [&] {  // two statements: the order of the draws is ours, not the compiler's
    const double mantissa = gauss(rng);
    return mantissa * std::pow(10.0, decade(rng));
  };
  FlightLog log;
  log.vehicle = "awkward vehicle, with a comma";
  log.method = "RKMK4";
  log.scenario = "synthetic";
  double t = 0.0;
  for (int i = 0; i < n_rows; ++i) {
    LogRow r;
    t += 1.0 / 3.0 + std::abs(value()) * 1e-12;
    r.t = t;
    r.s_E = Eigen::Vector3d(value(), value(), value());
    r.v_E = Eigen::Vector3d(value(), -0.0, value());
    r.q_EB = Eigen::Quaterniond(Eigen::Vector4d::NullaryExpr([&](Eigen::Index) { return gauss(rng); })
                                    .normalized());
    r.omega_B = Eigen::Vector3d(value(), value(), std::numeric_limits<double>::denorm_min());
    r.specific_force_B = Eigen::Vector3d(value(), value(), 9.81 + value());
    r.rotor_speed = Eigen::Vector4d(value(), -value(), value(), -value());
    r.command = Eigen::Vector4d(value(), value(), value(), value());
    r.saturated = (i % 3 == 0);
    r.s_ref_E = Eigen::Vector3d(value(), value(), 1.0 / 3.0);
    log.rows.push_back(r);
  }
  return log;
}

std::vector<double> flatten(const LogRow& r) {
  return {r.t,           r.s_E.x(),     r.s_E.y(),     r.s_E.z(),     r.v_E.x(),
          r.v_E.y(),     r.v_E.z(),     r.q_EB.w(),    r.q_EB.x(),    r.q_EB.y(),
          r.q_EB.z(),    r.omega_B.x(), r.omega_B.y(), r.omega_B.z(), r.specific_force_B.x(),
          r.specific_force_B.y(), r.specific_force_B.z(), r.rotor_speed(0), r.rotor_speed(1),
          r.rotor_speed(2), r.rotor_speed(3), r.command(0), r.command(1), r.command(2), r.command(3),
          r.saturated ? 1.0 : 0.0, r.s_ref_E.x(), r.s_ref_E.y(), r.s_ref_E.z()};
}

std::string csvOf(const FlightLog& log, CsvOptions options = {}) {
  std::ostringstream os;
  log.writeCsv(os, options);
  return os.str();
}

std::string readError(const std::string& text) {
  std::istringstream in(text);
  return messageOf<InvalidArgument>([&] { readCsv(in, "test.csv"); });
}

std::string fileContents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh directory under the system's temporary directory, removed at the end.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "liedyn-flight-log-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::size_t entries() const {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(path_)) ++n;
    return n;
  }

 private:
  std::filesystem::path path_;
};

TEST(FlightLogCsv, LosslessRoundTripIsBitExact) {
  const FlightLog log = awkwardLog(200);
  std::istringstream in(csvOf(log, CsvOptions{.lossless = true}));
  const FlightLog back = readCsv(in, "memory");
  EXPECT_EQ(back.vehicle, log.vehicle);
  EXPECT_EQ(back.method, log.method);
  EXPECT_EQ(back.scenario, log.scenario);
  ASSERT_EQ(back.rows.size(), log.rows.size());
  int mismatches = 0;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const std::vector<double> a = flatten(log.rows[i]), b = flatten(back.rows[i]);
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(FlightLogCsv, DefaultTwelveDigitsRoundTripWithinOneEMinus11Relative) {
  const FlightLog log = awkwardLog(200);
  const std::string csv = csvOf(log);
  EXPECT_THAT(csv, HasSubstr(",0.333333333333\n"));  // s_ref_z = 1/3 to 12 digits
  std::istringstream in(csv);
  const FlightLog back = readCsv(in, "memory");
  ASSERT_EQ(back.rows.size(), log.rows.size());
  // 12 significant digits: relative rounding error <= 0.5e-11.
  constexpr double kTwelveDigits = 1e-11;
  double worst = 0.0;
  bool any_inexact = false;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const std::vector<double> a = flatten(log.rows[i]), b = flatten(back.rows[i]);
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (a[k] != b[k]) any_inexact = true;
      if (a[k] != 0.0) worst = std::max(worst, std::abs(b[k] - a[k]) / std::abs(a[k]));
    }
  }
  EXPECT_LT(worst, kTwelveDigits);
  EXPECT_TRUE(any_inexact) << "the default output should be shorter than lossless";
}

TEST(FlightLogCsv, TheHeaderIsTheDocumentedColumnList) {
  const std::string csv = csvOf(awkwardLog(1));
  EXPECT_THAT(csv, HasSubstr("\nt,s_x,s_y,s_z,v_x,v_y,v_z,q_w,q_x,q_y,q_z,omega_x,omega_y,omega_z,"
                             "f_x,f_y,f_z,rotor_1,rotor_2,rotor_3,rotor_4,cmd_thrust,cmd_n1,cmd_n2,"
                             "cmd_n3,saturated,s_ref_x,s_ref_y,s_ref_z\n"));
  EXPECT_EQ(logColumns().size(), 29u);
}

// The writer's text with one line replaced (1-based), or one substring.
std::string withLine(std::string text, int line_number, const std::string& replacement) {
  std::istringstream in(text);
  std::ostringstream out;
  int n = 0;
  for (std::string line; std::getline(in, line);) out << (++n == line_number ? replacement : line) << '\n';
  return out.str();
}
std::string lineOf(const std::string& text, int line_number) {
  std::istringstream in(text);
  std::string line;
  for (int n = 0; n < line_number; ++n) std::getline(in, line);
  return line;
}
std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  if (at == std::string::npos) throw std::logic_error("replaced: '" + from + "' not found");
  return s.replace(at, from.size(), to);
}
std::string fieldsReplaced(const std::string& line, int field, const std::string& value) {
  std::vector<std::string> f;
  std::stringstream in(line);
  for (std::string x; std::getline(in, x, ',');) f.push_back(x);
  f.at(field) = value;
  std::string out;
  for (std::size_t i = 0; i < f.size(); ++i) out += (i ? "," : "") + f[i];
  return out;
}

// Layout of the writer's text: 5 comment lines, the header on line 6, row
// k (0-based) on line 7 + k.
constexpr int kHeaderLine = 6;
constexpr int kFirstRowLine = 7;

TEST(FlightLogCsv, EveryMalformedInputIsAnErrorNamingSourceLineAndColumn) {
  const std::string good = csvOf(awkwardLog(4), CsvOptions{.lossless = true});
  ASSERT_EQ(readError(good), "");
  const std::string header = lineOf(good, kHeaderLine);

  const std::string missing = readError(withLine(good, kHeaderLine, replaced(header, ",omega_y", "")));
  EXPECT_THAT(missing, HasSubstr("test.csv: line 6"));
  EXPECT_THAT(missing, HasSubstr("missing column 'omega_y'"));

  const std::string unknown = readError(withLine(good, kHeaderLine, header + ",extra"));
  EXPECT_THAT(unknown, HasSubstr("line 6"));
  EXPECT_THAT(unknown, HasSubstr("unknown column 'extra'"));

  const std::string swapped = readError(withLine(good, kHeaderLine, replaced(header, "s_x,s_y", "s_y,s_x")));
  EXPECT_THAT(swapped, HasSubstr("header column 2 is 's_y', expected 's_x'"));

  const std::string row1 = lineOf(good, kFirstRowLine + 1);
  const std::string short_row = readError(withLine(good, kFirstRowLine + 1, row1.substr(0, row1.rfind(','))));
  EXPECT_THAT(short_row, HasSubstr("test.csv: line 8: 28 fields, expected 29"));

  const std::string not_number = readError(withLine(good, kFirstRowLine, fieldsReplaced(lineOf(good, kFirstRowLine), 2, "abc")));
  EXPECT_THAT(not_number, HasSubstr("test.csv: line 7, column 's_y': 'abc' is not a number"));

  const std::string trailing = readError(withLine(good, kFirstRowLine, fieldsReplaced(lineOf(good, kFirstRowLine), 4, "1.5x")));
  EXPECT_THAT(trailing, HasSubstr("line 7, column 'v_x': '1.5x' is not a number"));

  const std::string empty = readError(withLine(good, kFirstRowLine, fieldsReplaced(lineOf(good, kFirstRowLine), 7, "")));
  EXPECT_THAT(empty, HasSubstr("line 7, column 'q_w': '' is not a number"));

  const std::string nan = readError(withLine(good, kFirstRowLine + 2, fieldsReplaced(lineOf(good, kFirstRowLine + 2), 13, "nan")));
  EXPECT_THAT(nan, HasSubstr("line 9, column 'omega_z': 'nan' is not finite"));

  const std::string inf = readError(withLine(good, kFirstRowLine + 2, fieldsReplaced(lineOf(good, kFirstRowLine + 2), 21, "-inf")));
  EXPECT_THAT(inf, HasSubstr("line 9, column 'cmd_thrust': '-inf' is not finite"));

  const std::string saturated = readError(withLine(good, kFirstRowLine, fieldsReplaced(lineOf(good, kFirstRowLine), 25, "2")));
  EXPECT_THAT(saturated, HasSubstr("line 7, column 'saturated': 2 is neither 0 nor 1"));

  const std::string backwards = readError(withLine(good, kFirstRowLine + 3, fieldsReplaced(lineOf(good, kFirstRowLine + 3), 0, "0.1")));
  EXPECT_THAT(backwards, HasSubstr("test.csv: line 10, column 't': 0.1 is before the previous row's t"));

  EXPECT_THAT(readError("# only a comment\n"), HasSubstr("test.csv: no header line"));
  EXPECT_THAT(readError(""), HasSubstr("test.csv: no header line"));
}

TEST(FlightLogCsv, CrlfLinesAndAnEmptyLogAreRead) {
  FlightLog log = awkwardLog(3);
  std::string crlf;
  for (const char c : csvOf(log, CsvOptions{.lossless = true})) crlf += (c == '\n') ? std::string("\r\n") : std::string(1, c);
  std::istringstream in(crlf);
  const FlightLog back = readCsv(in, "crlf");
  ASSERT_EQ(back.rows.size(), 3u);
  EXPECT_EQ(back.rows[2].t, log.rows[2].t);
  EXPECT_EQ(back.vehicle, log.vehicle);
  log.rows.clear();
  std::istringstream none(csvOf(log));
  EXPECT_TRUE(readCsv(none, "empty").rows.empty());
}

TEST(FlightLogFile, WritesAtomicallyAndReadsBack) {
  const TempDir dir;
  const std::string path = dir.file("flight.csv");
  const FlightLog first = awkwardLog(10), second = awkwardLog(20);
  first.writeCsvFile(path, CsvOptions{.lossless = true});
  EXPECT_EQ(fileContents(path), csvOf(first, CsvOptions{.lossless = true}));
  second.writeCsvFile(path);  // replaces the file
  EXPECT_EQ(fileContents(path), csvOf(second));
  EXPECT_EQ(readCsvFile(path).rows.size(), 20u);
  EXPECT_EQ(dir.entries(), 1u) << "no temporary file is left behind";
}

TEST(FlightLogFile, RefusesALogWithNaNAndLeavesTheExistingFileUntouched) {
  const TempDir dir;
  const std::string path = dir.file("flight.csv");
  awkwardLog(5).writeCsvFile(path);
  const std::string before = fileContents(path);
  FlightLog bad = awkwardLog(5);
  bad.rows[2].s_E.y() = std::numeric_limits<double>::quiet_NaN();
  const std::string error = messageOf<InvalidArgument>([&] { bad.writeCsvFile(path); });
  EXPECT_THAT(error, HasSubstr("row 2"));
  EXPECT_THAT(error, HasSubstr("column 's_y'"));
  EXPECT_EQ(fileContents(path), before);
  EXPECT_EQ(dir.entries(), 1u);
}

TEST(FlightLogFile, RefusesTimeGoingBackwardsAndANameWithALineBreak) {
  FlightLog log = awkwardLog(5);
  log.rows[3].t = log.rows[1].t;
  EXPECT_THAT(messageOf<InvalidArgument>([&] { log.validate(); }), HasSubstr("row 3, column 't'"));
  FlightLog named = awkwardLog(2);
  named.scenario = "two\nlines";
  EXPECT_THAT(messageOf<InvalidArgument>([&] { named.validate(); }), HasSubstr("scenario"));
  FlightLog ok = awkwardLog(5);
  ok.rows[3].t = ok.rows[2].t;  // equal times are allowed (non-decreasing)
  EXPECT_EQ(messageOf<InvalidArgument>([&] { ok.validate(); }), "");
}

TEST(FlightLogFile, IoErrorsNameThePath) {
  const TempDir dir;
  const std::string no_dir = dir.file("no-such-directory") + "/flight.csv";
  const std::string write_error = messageOf<std::runtime_error>([&] { awkwardLog(2).writeCsvFile(no_dir); });
  EXPECT_THAT(write_error, HasSubstr(no_dir));
  EXPECT_THAT(write_error, HasSubstr("No such file or directory"));
  EXPECT_FALSE(std::filesystem::exists(no_dir));
  const std::string missing = dir.file("missing.csv");
  const std::string read_error = messageOf<std::runtime_error>([&] { readCsvFile(missing); });
  EXPECT_THAT(read_error, HasSubstr(missing));
  EXPECT_THAT(read_error, HasSubstr("No such file or directory"));
}

}  // namespace
}  // namespace liedyn::quad
