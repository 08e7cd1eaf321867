// The ULog reader against a peer's own expected outputs: pyulog's
// test/sample_info.txt and test/sample_messages.txt for test/sample.ulg
// (PX4/pyulog @ 3cf17793, BSD-3-Clause; /work/shared/data/px4-ulog-sample).
// Every line of both files is parsed here and compared with what the reader
// gives, formatted as pyulog's `ulog_info` and `ulog_messages` format them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "ident/ident_test_support.hpp"
#include "liedyn/core/error.hpp"
#include "liedyn/ident/ulog.hpp"

namespace liedyn::ident {
namespace {

std::string sampleDir() { return test::sharedDataDir() + "/px4-ulog-sample"; }

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// h:mm:ss of a microsecond count, as pyulog prints times (divmod of int(t / 1e6)).
std::string hms(std::uint64_t us) {
  const std::uint64_t s = us / 1000000;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%llu:%02llu:%02llu", static_cast<unsigned long long>(s / 3600),
                static_cast<unsigned long long>((s / 60) % 60), static_cast<unsigned long long>(s % 60));
  return buf;
}

// pyulog's show_info(ulog, verbose=False), line by line (pyulog/info.py).
std::vector<std::string> infoListing(const ULog& log) {
  std::vector<std::string> out;
  out.push_back("Logging start time: " + hms(log.startTimestamp()) +
                ", duration: " + hms(log.lastTimestamp() - log.startTimestamp()));
  const auto& d = log.dropouts();
  if (d.empty()) {
    out.push_back("No Dropouts");
  } else {
    double total = 0;
    int max = 0;
    for (const ULogDropout& x : d) {
      total += x.duration_ms;
      max = std::max<int>(max, x.duration_ms);
    }
    char buf[160];
    std::snprintf(buf, sizeof buf, "Dropouts: count: %zu, total duration: %.1f s, max: %d ms, mean: %d ms",
                  d.size(), total / 1000.0, max, static_cast<int>(total / static_cast<double>(d.size())));
    out.push_back(buf);
  }
  out.push_back("Info Messages:");
  for (const auto& [k, v] : log.info())
    if (k.rfind("perf_", 0) != 0) out.push_back(" " + k + ": " + v.toString());
  out.push_back("");
  char head[128];
  std::snprintf(head, sizeof head, "%-41s %-7s, %-10s", "Name (multi id, message size in bytes)",
                "number of data points", "total bytes");
  out.push_back(head);
  for (const ULogSubscription& s : log.subscriptions()) {
    if (s.size() == 0) continue;  // pyulog keeps only subscriptions with data
    const std::string name_id =
        s.name + " (" + std::to_string(s.multi_id) + ", " + std::to_string(s.message_size) + ")";
    char buf[160];
    std::snprintf(buf, sizeof buf, " %-40s %7zu %10zu", name_id.c_str(), s.size(), s.message_size * s.size());
    out.push_back(buf);
  }
  return out;
}

TEST(ULogSample, InfoMatchesPyulogLineByLine) {
  if (!std::filesystem::exists(sampleDir())) GTEST_SKIP() << "no " << sampleDir();
  const ULog log = ULog::readFile(sampleDir() + "/sample.ulg");
  const std::vector<std::string> expected = lines(sampleDir() + "/sample_info.txt");
  const std::vector<std::string> got = infoListing(log);
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(got[i], expected[i]) << "line " << i + 1;
}

// The topic rows of sample_info.txt parsed field by field (name, multi id,
// message size, data points, bytes), compared with the reader's numbers.
TEST(ULogSample, TopicTableFields) {
  if (!std::filesystem::exists(sampleDir())) GTEST_SKIP() << "no " << sampleDir();
  const ULog log = ULog::readFile(sampleDir() + "/sample.ulg");
  const std::vector<std::string> expected = lines(sampleDir() + "/sample_info.txt");
  std::size_t rows = 0;
  bool in_table = false;
  for (const std::string& l : expected) {
    if (l.rfind("Name (multi id", 0) == 0) {
      in_table = true;
      continue;
    }
    if (!in_table || l.empty()) continue;
    std::istringstream in(l);
    std::string name, paren;
    int multi = -1;
    std::size_t size = 0, points = 0, bytes = 0;
    char c1 = 0, c2 = 0, c3 = 0;
    in >> name >> c1 >> multi >> c2 >> size >> c3 >> points >> bytes;
    ASSERT_TRUE(in && c1 == '(' && c2 == ',' && c3 == ')') << l;
    const ULogSubscription& s = log.subscription(name, multi);
    EXPECT_EQ(s.message_size, size) << name;
    EXPECT_EQ(s.size(), points) << name;
    EXPECT_EQ(s.message_size * s.size(), bytes) << name;
    ++rows;
  }
  EXPECT_EQ(rows, 15u);
}

// pyulog's messages.py of that version: "h:mm:ss LEVEL: text" per message.
TEST(ULogSample, LoggedMessagesMatchPyulog) {
  if (!std::filesystem::exists(sampleDir())) GTEST_SKIP() << "no " << sampleDir();
  const ULog log = ULog::readFile(sampleDir() + "/sample.ulg");
  const std::vector<std::string> expected = lines(sampleDir() + "/sample_messages.txt");
  std::vector<std::string> got;
  for (const ULogLoggedMessage& m : log.loggedMessages())
    got.push_back(hms(m.timestamp_us) + " " + std::string(m.levelName()) + ": " + m.text);
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(got[i], expected[i]) << "line " << i + 1;
}

TEST(ULogSample, DefinitionsParametersAndSeries) {
  if (!std::filesystem::exists(sampleDir())) GTEST_SKIP() << "no " << sampleDir();
  const ULog log = ULog::readFile(sampleDir() + "/sample.ulg");
  EXPECT_EQ(log.version(), 0);  // this early log predates version 1
  EXPECT_EQ(log.unknownMessages(), 0u);
  EXPECT_FALSE(log.truncatedAt().has_value());
  EXPECT_GT(log.parameters().size(), 100u);
  // Parameters are int32_t or float (the reader rejects anything else).
  for (const auto& [name, v] : log.parameters()) EXPECT_TRUE(v.type == "int32_t" || v.type == "float") << name;
  // A field series: sensor_combined.gyro_rad[0] with its timestamps.
  const ULogSeries g = log.series("sensor_combined.gyro_rad[0]");
  ASSERT_EQ(g.t.size(), 17070u);
  for (std::size_t i = 1; i < g.t.size(); ++i) ASSERT_GE(g.t[i], g.t[i - 1]) << i;
  // A vehicle at rest on the bench: the gyro reads small rates.
  double mean = 0;
  for (double v : g.value) mean += v / static_cast<double>(g.value.size());
  EXPECT_LT(std::abs(mean), 0.05);
  // Accelerometer at rest: |specific force| is about g (FRD: z about -9.8).
  const ULogSeries az = log.series("sensor_combined.accelerometer_m_s2[2]");
  EXPECT_NEAR(az.value[az.value.size() / 2], -9.81, 0.5);
  // vehicle_attitude.q[0..3] is a unit quaternion.
  const ULogSubscription& att = log.subscription("vehicle_attitude");
  for (std::size_t i = 0; i < att.size(); i += 100) {
    double n2 = 0;
    for (int k = 0; k < 4; ++k) {
      const double q = att.value(i, *att.field("q[" + std::to_string(k) + "]"));
      n2 += q * q;
    }
    EXPECT_NEAR(n2, 1.0, 1e-5) << i;
  }
  // The unarmed vehicle's outputs sit at 900 PWM.
  const ULogSeries out0 = log.series("actuator_outputs.output[0]");
  EXPECT_NEAR(out0.value[out0.value.size() / 2], 900.0, 1e-3);
}

TEST(ULogSample, LookupErrorsNameWhatIsMissing) {
  if (!std::filesystem::exists(sampleDir())) GTEST_SKIP() << "no " << sampleDir();
  const ULog log = ULog::readFile(sampleDir() + "/sample.ulg");
  test::expectInvalid([&] { (void)log.series("no_such_topic.x"); }, "no topic 'no_such_topic'");
  test::expectInvalid([&] { (void)log.series("sensor_combined.gyro_rad[7]"); },
                      "has no field 'gyro_rad[7]'");
  test::expectInvalid([&] { (void)log.series("sensor_combined:1.gyro_rad[0]"); }, "multi id 1");
  test::expectInvalid([&] { (void)log.series("sensor_combined"); }, "not \"topic.field\"");
}

}  // namespace
}  // namespace liedyn::ident
