// The ULog reader on logs written here, message by message (the format of
// PX4's "ULog File Format"): nested types, arrays, padding, multi-instance
// topics, every message type; every corruption the reader names; and a
// deterministic fuzz loop (seeded byte flips and truncations) over a small
// synthetic log and over the head of the pyulog sample: every variant
// either parses or throws liedyn::InvalidArgument naming a byte offset.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "ident/ident_test_support.hpp"
#include "liedyn/ident/ulog.hpp"

namespace liedyn::ident {
namespace {

using Bytes = std::vector<std::uint8_t>;

class Writer {
 public:
  explicit Writer(std::uint64_t t0 = 1000, std::uint8_t version = 1) {
    b = {0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35, version};  // magic, version
    put(t0);
  }
  template <typename T>
  void put(T v) {
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    b.insert(b.end(), raw, raw + sizeof(T));
  }
  void msg(char type, const Bytes& payload) {
    put(static_cast<std::uint16_t>(payload.size()));
    b.push_back(static_cast<std::uint8_t>(type));
    b.insert(b.end(), payload.begin(), payload.end());
  }
  static Bytes str(const std::string& s) { return Bytes(s.begin(), s.end()); }
  template <typename T>
  static void append(Bytes& p, T v) {
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    p.insert(p.end(), raw, raw + sizeof(T));
  }
  void flags(std::uint8_t incompat0 = 0, std::uint64_t appended = 0) {
    Bytes p(16, 0);
    p[8] = incompat0;
    append(p, appended);
    append(p, std::uint64_t{0});
    append(p, std::uint64_t{0});
    msg('B', p);
  }
  void format(const std::string& f) { msg('F', str(f)); }
  template <typename T>
  void keyValue(char type, const std::string& key, T v, std::optional<std::uint8_t> prefix = {}) {
    Bytes p;
    if (prefix) p.push_back(*prefix);
    p.push_back(static_cast<std::uint8_t>(key.size()));
    const Bytes k = str(key);
    p.insert(p.end(), k.begin(), k.end());
    if constexpr (std::is_same_v<T, std::string>) {
      p.insert(p.end(), v.begin(), v.end());
    } else {
      append(p, v);
    }
    msg(type, p);
  }
  void add(std::uint8_t multi, std::uint16_t id, const std::string& name) {
    Bytes p{multi};
    append(p, id);
    const Bytes n = str(name);
    p.insert(p.end(), n.begin(), n.end());
    msg('A', p);
  }
  void data(std::uint16_t id, const Bytes& fields) {
    Bytes p;
    append(p, id);
    p.insert(p.end(), fields.begin(), fields.end());
    msg('D', p);
  }
  void log(char level, std::uint64_t t, const std::string& text) {
    Bytes p{static_cast<std::uint8_t>(level)};
    append(p, t);
    const Bytes s = str(text);
    p.insert(p.end(), s.begin(), s.end());
    msg('L', p);
  }
  void tagged(char level, std::uint16_t tag, std::uint64_t t, const std::string& text) {
    Bytes p{static_cast<std::uint8_t>(level)};
    append(p, tag);
    append(p, t);
    const Bytes s = str(text);
    p.insert(p.end(), s.begin(), s.end());
    msg('C', p);
  }
  Bytes b;
};

// One "imu" message: timestamp, float gyro[3], a middle padding byte
// array, a nested "esc" array of 2, an int16, and trailing padding.
Bytes imuFields(std::uint64_t t, float g0, std::int16_t temp, bool with_trailing_padding) {
  Bytes p;
  Writer::append(p, t);
  for (float g : {g0, 2 * g0, 3 * g0}) Writer::append(p, g);
  p.push_back(0xAA);  // _padding0[1]
  for (int e = 0; e < 2; ++e) {
    Writer::append(p, static_cast<std::int32_t>(1000 * (e + 1)));  // esc[e].rpm
    p.push_back(static_cast<std::uint8_t>(e));                   // esc[e].id
  }
  Writer::append(p, temp);
  if (with_trailing_padding) {
    p.push_back(0);
    p.push_back(0);
  }
  return p;
}

Bytes syntheticLog() {
  Writer w;
  w.flags();
  w.format("esc_report:int32_t rpm;uint8_t id;");
  w.format("imu:uint64_t timestamp;float[3] gyro;uint8_t[1] _padding0;esc_report[2] esc;int16_t temp;"
           "uint8_t[2] _padding1;");
  w.format("bat:uint64_t timestamp;double voltage;char[4] name;bool ok;");
  w.keyValue('I', "char[3] sys_name", std::string("PX4"));
  w.keyValue('I', "int32_t time_ref_utc", std::int32_t{-7});
  w.keyValue('I', "float scale", 0.5f);
  w.keyValue('M', "char[2] perf", std::string("ab"), std::uint8_t{0});
  w.keyValue('M', "char[2] perf", std::string("cd"), std::uint8_t{1});
  w.keyValue('M', "char[2] perf", std::string("ef"), std::uint8_t{0});
  w.keyValue('P', "int32_t SYS_AUTOSTART", std::int32_t{4001});
  w.keyValue('P', "float MC_ROLL_P", 6.5f);
  w.keyValue('Q', "float MC_ROLL_P", 7.0f, std::uint8_t{0x3});
  w.add(0, 1, "imu");
  w.add(1, 2, "imu");
  w.add(0, 3, "bat");
  w.msg('S', {0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12});
  for (int i = 0; i < 5; ++i) {
    w.data(1, imuFields(2000 + 10 * static_cast<std::uint64_t>(i), 0.1f * static_cast<float>(i), 25, i % 2 == 0));
    w.data(2, imuFields(2005 + 10 * static_cast<std::uint64_t>(i), -1.0f, -3, false));
  }
  Bytes bat;
  Writer::append(bat, std::uint64_t{2100});
  Writer::append(bat, 12.25);
  for (char c : std::string("main")) bat.push_back(static_cast<std::uint8_t>(c));
  bat.push_back(1);
  w.data(3, bat);
  w.log('6', 2050, "hello");
  w.tagged('3', 7, 2060, "tagged");
  Bytes dropout;
  Writer::append(dropout, std::uint16_t{42});
  w.msg('O', dropout);
  w.keyValue('P', "float MC_ROLL_P", 6.75f);
  Bytes remove;
  Writer::append(remove, std::uint16_t{2});
  w.msg('R', remove);
  w.msg('X', {1, 2, 3});  // a message type this reader does not know: skipped
  return w.b;
}

TEST(ULogSynthetic, EveryMessageType) {
  const ULog log = ULog::parse(syntheticLog(), "synthetic");
  EXPECT_EQ(log.version(), 1);
  EXPECT_EQ(log.startTimestamp(), 1000u);
  EXPECT_EQ(log.lastTimestamp(), 2100u);
  EXPECT_EQ(log.info().at("sys_name").toString(), "PX4");
  EXPECT_EQ(log.info().at("time_ref_utc").toString(), "-7");
  EXPECT_EQ(log.info().at("scale").toString(), "0.5");
  ASSERT_EQ(log.infoMultiple().at("perf").size(), 2u);
  EXPECT_EQ(log.infoMultiple().at("perf")[0].size(), 2u);
  EXPECT_EQ(log.infoMultiple().at("perf")[0][1].toString(), "cd");
  EXPECT_EQ(log.parameters().at("SYS_AUTOSTART").toDouble(), 4001.0);
  EXPECT_EQ(log.parameters().at("MC_ROLL_P").toDouble(), 6.5);
  EXPECT_EQ(log.defaultParameters().at(0).at("MC_ROLL_P").toDouble(), 7.0);
  EXPECT_EQ(log.defaultParameters().at(1).at("MC_ROLL_P").toDouble(), 7.0);
  ASSERT_EQ(log.changedParameters().size(), 1u);
  EXPECT_EQ(log.changedParameters()[0].value.toDouble(), 6.75);
  EXPECT_EQ(log.changedParameters()[0].timestamp_us, 2100u);
  ASSERT_EQ(log.loggedMessages().size(), 2u);
  EXPECT_EQ(log.loggedMessages()[0].levelName(), "INFO");
  EXPECT_EQ(log.loggedMessages()[0].text, "hello");
  EXPECT_FALSE(log.loggedMessages()[0].tag.has_value());
  EXPECT_EQ(log.loggedMessages()[1].levelName(), "ERROR");
  EXPECT_EQ(*log.loggedMessages()[1].tag, 7);
  ASSERT_EQ(log.dropouts().size(), 1u);
  EXPECT_EQ(log.dropouts()[0].duration_ms, 42);
  EXPECT_EQ(log.dropouts()[0].timestamp_us, 2100u);
  EXPECT_EQ(log.syncCount(), 1u);
  EXPECT_EQ(log.unknownMessages(), 1u);

  // Flattening: nested arrays expand, middle padding stays, trailing goes.
  const ULogSubscription& imu = log.subscription("imu", 0);
  std::vector<std::string> names;
  for (const ULogFlatField& f : imu.fields) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"timestamp", "gyro[0]", "gyro[1]", "gyro[2]", "_padding0",
                                             "esc[0].rpm", "esc[0].id", "esc[1].rpm", "esc[1].id", "temp"}));
  EXPECT_EQ(imu.message_size, 8u + 12u + 1u + 2u * 5u + 2u);
  EXPECT_EQ(imu.field("esc[1].rpm")->offset, 8u + 12u + 1u + 5u);
  EXPECT_EQ(imu.size(), 5u);  // with and without the trailing padding bytes
  const ULogSeries g1 = log.series("imu.gyro[1]");
  EXPECT_EQ(g1.t, (std::vector<double>{2000e-6, 2010e-6, 2020e-6, 2030e-6, 2040e-6}));
  EXPECT_FLOAT_EQ(static_cast<float>(g1.value[3]), 2 * 0.3f);
  EXPECT_EQ(log.series("imu.esc[1].rpm").value[0], 2000.0);
  EXPECT_EQ(log.series("imu.temp").value[4], 25.0);
  // The second instance.
  EXPECT_EQ(log.series("imu:1.temp").value[0], -3.0);
  EXPECT_EQ(log.series("imu:1.gyro[0]").t[0], 2005e-6);
  // double, char and bool fields.
  EXPECT_EQ(log.series("bat.voltage").value[0], 12.25);
  EXPECT_EQ(log.series("bat.name[0]").value[0], 'm');
  EXPECT_EQ(log.series("bat.ok").value[0], 1.0);
}

Bytes withFlags(std::uint8_t incompat0) {
  Writer w;
  w.flags(incompat0);
  w.format("t:uint64_t timestamp;");
  return w.b;
}

TEST(ULogSynthetic, CorruptionsNameTheirByte) {
  auto bad = [](const Bytes& b, const std::string& needle) {
    test::expectInvalid([&] { (void)ULog::parse(b, "x.ulg"); }, needle);
  };
  bad(Bytes{0x55, 0x4c}, "x.ulg: byte 0: file is 2 bytes, shorter than the 16-byte ULog header");
  {
    Bytes b = syntheticLog();
    b[1] = 'X';
    bad(b, "byte 0: not a ULog file");
  }
  bad(withFlags(0x2), "byte 16: unknown incompatible flag set in byte 0");
  {
    Writer w;
    w.format("t:uint64_t timestamp;");
    w.flags();
    bad(w.b, "the flag bits message 'B' must be the first message");
  }
  {
    Writer w;
    w.format("t:uint64_t timestamp;nope x;");
    const std::size_t at = w.b.size();
    w.add(0, 1, "t");
    bad(w.b, "byte " + std::to_string(at) + ": format 'nope' is not defined");
  }
  {
    Writer w;
    w.format("a:uint64_t timestamp;a[2] self;");
    w.add(0, 1, "a");
    bad(w.b, "format 'a' contains itself");
  }
  {
    Writer w;
    w.format("t:uint64_t timestamp;float x;");
    w.add(0, 1, "t");
    const std::size_t at = w.b.size();
    w.data(9, Bytes(12, 0));
    bad(w.b, "byte " + std::to_string(at) + ": data message for msg_id 9, which is not subscribed");
  }
  {
    Writer w;
    w.format("t:uint64_t timestamp;float x;");
    w.add(0, 1, "t");
    w.data(1, Bytes(11, 0));
    bad(w.b, "data message of 't' has 11 bytes, its format 12");
  }
  {
    Writer w;
    w.format("t:float x;");
    w.add(0, 1, "t");
    bad(w.b, "topic 't' has no uint64_t timestamp field");
  }
  {
    Writer w;
    w.msg('S', {1, 2, 3, 4, 5, 6, 7, 8});
    bad(w.b, "sync message without the sync marker");
  }
  {
    Writer w;
    w.keyValue('I', "int32_t x", std::int16_t{1});
    bad(w.b, "'x': a int32_t value has 2 bytes, not 4");
  }
  {
    Writer w;
    w.keyValue('P', "double x", 1.0);
    bad(w.b, "parameter message 'P' of type double");
  }
  {
    Writer w;
    w.format("t:uint64_t timestamp;float[70000] x;");
    w.add(0, 1, "t");
    bad(w.b, "array size in 'float[70000]' is not 1..65535");
  }
  {
    Writer w;
    w.format("t:uint64_t timestamp;double[9000] x;");
    w.add(0, 1, "t");
    bad(w.b, "larger than a ULog message can be");
  }
}

// Every truncation of the synthetic log: an error naming the byte where the
// cut message starts; with allow_truncated_end, what precedes it is read.
TEST(ULogSynthetic, EveryTruncation) {
  const Bytes full = syntheticLog();
  const ULog whole = ULog::parse(full, "full");
  for (std::size_t n = 16; n < full.size(); ++n) {
    const Bytes cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    bool complete = true;  // the cut falls between messages
    try {
      const ULog log = ULog::parse(cut, "cut");
      EXPECT_FALSE(log.truncatedAt().has_value());
    } catch (const InvalidArgument& e) {
      complete = false;
      EXPECT_NE(std::string(e.what()).find("truncated file"), std::string::npos) << e.what();
    }
    ULogOptions o;
    o.allow_truncated_end = true;
    const ULog log = ULog::parse(cut, "cut", o);
    EXPECT_EQ(log.truncatedAt().has_value(), !complete) << n;
    if (log.truncatedAt()) {
      EXPECT_LT(*log.truncatedAt(), n);
    }
  }
  EXPECT_FALSE(whole.truncatedAt().has_value());
}

TEST(ULogSynthetic, AppendedData) {
  // A log whose data continues at an appended offset: the bytes between the
  // last complete message and the offset are not part of it.
  Writer w;
  w.flags(0x1, 0);  // offset filled in below
  w.format("t:uint64_t timestamp;float x;");
  w.add(0, 1, "t");
  Bytes d1;
  Writer::append(d1, std::uint64_t{5000});
  Writer::append(d1, 1.5f);
  w.data(1, d1);
  // A message cut by the appended offset (the logger stopped mid-write).
  w.put(std::uint16_t{14});
  w.b.push_back('D');
  w.b.push_back(1);
  const std::uint64_t offset = w.b.size();
  Bytes d2;
  Writer::append(d2, std::uint64_t{6000});
  Writer::append(d2, 2.5f);
  w.data(1, d2);
  std::memcpy(w.b.data() + 16 + 3 + 16, &offset, sizeof offset);
  const ULog log = ULog::parse(w.b, "appended");
  ASSERT_EQ(log.appendedOffsets().size(), 1u);
  EXPECT_EQ(log.series("t.x").value, (std::vector<double>{1.5, 2.5}));
  // An offset beyond the file is an error.
  const std::uint64_t beyond = w.b.size() + 1;
  std::memcpy(w.b.data() + 16 + 3 + 16, &beyond, sizeof beyond);
  test::expectInvalid([&] { (void)ULog::parse(w.b, "appended"); }, "appended offset 0");
}

// A parse either succeeds, with consistent results, or throws
// InvalidArgument naming a byte offset — nothing else, ever.
void parseOrNamedError(const Bytes& b, std::uint32_t variant) {
  for (bool allow : {false, true}) {
    ULogOptions o;
    o.allow_truncated_end = allow;
    try {
      const ULog log = ULog::parse(b, "fuzz", o);
      for (const ULogSubscription& s : log.subscriptions()) {
        ASSERT_EQ(s.data.size() % s.message_size, 0u) << variant;
        for (const ULogFlatField& f : s.fields) {
          ASSERT_LE(f.offset + ulogTypeSize(f.type), s.message_size) << variant;
          if (s.size() > 0) (void)s.value(s.size() - 1, f);
        }
      }
    } catch (const InvalidArgument& e) {
      const std::string what = e.what();
      ASSERT_NE(what.find("fuzz: byte "), std::string::npos) << variant << ": " << what;
    } catch (const std::exception& e) {
      FAIL() << "variant " << variant << ": not an InvalidArgument: " << e.what();
    }
  }
}

// Mutations: 1-8 random byte flips, or a random cut, or both; seeded, so a
// failure names a reproducible variant.
void fuzz(const Bytes& base, std::uint32_t seed, int variants) {
  std::mt19937 rng(seed);
  for (int v = 0; v < variants; ++v) {
    Bytes b = base;
    const int kind = static_cast<int>(rng() % 3);
    if (kind != 1) {
      const int flips = 1 + static_cast<int>(rng() % 8);
      for (int k = 0; k < flips; ++k) {
        // Half of the flips hit the first 512 bytes, where the definitions
        // (sizes, types, formats) are.
        const std::size_t limit = (rng() % 2 == 0) ? std::min<std::size_t>(512, b.size()) : b.size();
        b[rng() % limit] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
      }
    }
    if (kind != 0) b.resize(rng() % (b.size() + 1));
    parseOrNamedError(b, static_cast<std::uint32_t>(v));
    if (::testing::Test::HasFatalFailure()) return;
  }
}

// Fuzz budget: enough variants to hit every message type's checks many
// times, few enough for the normal test run (and for the sanitizer build).
constexpr int kSyntheticVariants = 20000;
constexpr int kSampleVariants = 2000;
// The head of the sample kept for fuzzing: its definitions (the formats,
// info and parameters end before byte ~22 kB) and the first data.
constexpr std::size_t kSampleHeadBytes = 32 * 1024;

TEST(ULogFuzz, SyntheticLogByteFlipsAndCuts) { fuzz(syntheticLog(), 20261213u, kSyntheticVariants); }

TEST(ULogFuzz, SampleHeadByteFlipsAndCuts) {
  const std::string path = test::sharedDataDir() + "/px4-ulog-sample/sample.ulg";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  std::ifstream in(path, std::ios::binary);
  Bytes head(kSampleHeadBytes);
  in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  ASSERT_EQ(static_cast<std::size_t>(in.gcount()), head.size());
  // The unmutated head is a log cut mid-message: readable only when allowed.
  ULogOptions o;
  o.allow_truncated_end = true;
  EXPECT_TRUE(ULog::parse(head, "head", o).truncatedAt().has_value());
  fuzz(head, 7u, kSampleVariants);
}

}  // namespace
}  // namespace liedyn::ident
