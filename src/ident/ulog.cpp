// Implements liedyn/ident/ulog.hpp (format: PX4 docs, "ULog File Format").
#include "liedyn/ident/ulog.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "liedyn/core/error.hpp"

namespace liedyn::ident {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the ULog reader copies little-endian fields directly");

// ULog file header: 7 magic bytes, 1 version byte, uint64 timestamp.
constexpr std::array<std::uint8_t, 7> kMagic = {0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35};
constexpr std::size_t kFileHeaderBytes = 16;
// Every message: uint16 msg_size, uint8 msg_type.
constexpr std::size_t kMessageHeaderBytes = 3;
// The sync message's payload (ULog spec, 'S').
constexpr std::array<std::uint8_t, 8> kSyncMagic = {0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12};
// 'B': compat_flags[8], incompat_flags[8], appended_offsets[3] (uint64).
constexpr std::size_t kFlagBitsBytes = 8 + 8 + 3 * 8;
// Incompat flag byte 0, bit 0: "data appended" (the only one defined).
constexpr std::uint8_t kIncompatDataAppended = 0x1;
// A data message's payload is at most 65535 - 2 bytes (uint16 msg_size minus
// the msg_id), so a format flattening to more can never be logged; the limit
// also bounds the work of flattening nested arrays.
constexpr std::size_t kMaxMessageBytes = 65535;
// Nesting deeper than this is a recursive (or absurd) format.
constexpr int kMaxNestingDepth = 32;
// Microseconds per second (ULog timestamps are in us); dividing by it is
// correctly rounded, so 2010 us is the double nearest 0.00201 s.
constexpr double kMicrosecondsPerSecond = 1e6;

struct BasicType {
  std::string_view name;
  ULogType type;
  std::size_t size;
};
constexpr std::array<BasicType, 12> kBasicTypes = {{
    {"int8_t", ULogType::kInt8, 1},     {"uint8_t", ULogType::kUInt8, 1},
    {"int16_t", ULogType::kInt16, 2},   {"uint16_t", ULogType::kUInt16, 2},
    {"int32_t", ULogType::kInt32, 4},   {"uint32_t", ULogType::kUInt32, 4},
    {"int64_t", ULogType::kInt64, 8},   {"uint64_t", ULogType::kUInt64, 8},
    {"float", ULogType::kFloat, 4},     {"double", ULogType::kDouble, 8},
    {"bool", ULogType::kBool, 1},       {"char", ULogType::kChar, 1},
}};

std::optional<BasicType> basicType(std::string_view name) {
  for (const BasicType& b : kBasicTypes)
    if (b.name == name) return b;
  return std::nullopt;
}

template <typename T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

double loadAsDouble(const std::uint8_t* p, ULogType type) {
  switch (type) {
    case ULogType::kInt8: return load<std::int8_t>(p);
    case ULogType::kUInt8: return load<std::uint8_t>(p);
    case ULogType::kInt16: return load<std::int16_t>(p);
    case ULogType::kUInt16: return load<std::uint16_t>(p);
    case ULogType::kInt32: return load<std::int32_t>(p);
    case ULogType::kUInt32: return load<std::uint32_t>(p);
    case ULogType::kInt64: return static_cast<double>(load<std::int64_t>(p));
    case ULogType::kUInt64: return static_cast<double>(load<std::uint64_t>(p));
    case ULogType::kFloat: return static_cast<double>(load<float>(p));
    case ULogType::kDouble: return load<double>(p);
    case ULogType::kBool: return load<std::uint8_t>(p);
    case ULogType::kChar: return load<std::int8_t>(p);
    case ULogType::kNested: break;
  }
  return 0.0;
}

std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

std::size_t ulogTypeSize(ULogType type) {
  for (const BasicType& b : kBasicTypes)
    if (b.type == type) return b.size;
  return 0;
}

std::string ULogValue::toString() const {
  if (const auto* i = std::get_if<std::int64_t>(&value)) return std::to_string(*i);
  if (const auto* u = std::get_if<std::uint64_t>(&value)) return std::to_string(*u);
  if (const auto* d = std::get_if<double>(&value)) {
    if (type == "float") {
      char buf[64];
      const auto r = std::to_chars(buf, buf + sizeof buf, static_cast<float>(*d));
      return std::string(buf, r.ptr);
    }
    return shortest(*d);
  }
  if (const auto* s = std::get_if<std::string>(&value)) return *s;
  const auto& bytes = std::get<std::vector<std::uint8_t>>(value);
  std::string out;
  for (std::uint8_t b : bytes) {
    static constexpr char kHex[] = "0123456789abcdef";
    out += kHex[b >> 4];
    out += kHex[b & 0xF];
  }
  return out;
}

double ULogValue::toDouble() const {
  if (const auto* i = std::get_if<std::int64_t>(&value)) return static_cast<double>(*i);
  if (const auto* u = std::get_if<std::uint64_t>(&value)) return static_cast<double>(*u);
  if (const auto* d = std::get_if<double>(&value)) return *d;
  detail::throwInvalid("ULogValue::toDouble: a value of type ", type, " is not a number");
}

std::string_view ULogLoggedMessage::levelName() const {
  // pyulog's names for the ASCII level digits '0'..'7' (syslog levels).
  static constexpr std::array<std::string_view, 8> kNames = {
      "EMERGENCY", "ALERT", "CRITICAL", "ERROR", "WARNING", "NOTICE", "INFO", "DEBUG"};
  if (level >= '0' && level <= '7') return kNames[level - '0'];
  return "UNKNOWN";
}

const ULogFlatField* ULogSubscription::field(std::string_view n) const {
  for (const ULogFlatField& f : fields)
    if (f.name == n) return &f;
  return nullptr;
}

std::uint64_t ULogSubscription::timestamp(std::size_t i) const {
  return load<std::uint64_t>(data.data() + i * message_size + timestamp_offset);
}

double ULogSubscription::value(std::size_t i, const ULogFlatField& f) const {
  return loadAsDouble(data.data() + i * message_size + f.offset, f.type);
}

// ---- the parser

class ULogParser {
 public:
  ULogParser(std::span<const std::uint8_t> bytes, ULog& out, ULogOptions options)
      : b_(bytes), out_(out), options_(options) {}

  void run() {
    if (b_.size() < kFileHeaderBytes)
      fail(0, "file is ", b_.size(), " bytes, shorter than the 16-byte ULog header");
    if (!std::equal(kMagic.begin(), kMagic.end(), b_.begin()))
      fail(0, "not a ULog file (the magic bytes 'ULog' 01 12 35 are missing)");
    out_.version_ = b_[7];
    out_.start_timestamp_us_ = load<std::uint64_t>(b_.data() + 8);
    out_.last_timestamp_us_ = out_.start_timestamp_us_;

    std::size_t pos = kFileHeaderBytes;
    bool in_definitions = true;
    std::size_t next_appended = 0;  // index into appended_offsets_
    while (pos < b_.size()) {
      // Appended data (incompat flag): the data section continues at each
      // appended offset; what lies between is not part of the log.
      // (A message never crosses an offset: see below; so pos reaches each
      // offset exactly or jumps to it.)
      if (next_appended < out_.appended_offsets_.size() && pos == out_.appended_offsets_[next_appended])
        ++next_appended;
      if (b_.size() - pos < kMessageHeaderBytes) {
        truncated(pos, "a message header needs 3 bytes, ", b_.size() - pos, " remain");
        return;
      }
      const std::size_t size = load<std::uint16_t>(b_.data() + pos);
      const std::uint8_t type = b_[pos + 2];
      if (b_.size() - pos - kMessageHeaderBytes < size) {
        truncated(pos, "message '", printable(type), "' declares ", size, " bytes, only ",
                  b_.size() - pos - kMessageHeaderBytes, " remain in the file");
        return;
      }
      std::size_t end = pos + kMessageHeaderBytes + size;
      if (next_appended < out_.appended_offsets_.size() &&
          end > out_.appended_offsets_[next_appended]) {
        // A message cut by the start of appended data: skip to it.
        pos = static_cast<std::size_t>(out_.appended_offsets_[next_appended]);
        ++next_appended;
        continue;
      }
      const std::span<const std::uint8_t> p = b_.subspan(pos + kMessageHeaderBytes, size);
      if (in_definitions && (type == 'A' || type == 'L' || type == 'C')) in_definitions = false;
      message(pos, type, p, in_definitions);
      pos = end;
    }
    finish();
  }

 private:
  template <typename... Parts>
  [[noreturn]] void fail(std::size_t offset, const Parts&... parts) const {
    detail::throwInvalid(out_.source_, ": byte ", offset, ": ", parts...);
  }

  template <typename... Parts>
  void truncated(std::size_t offset, const Parts&... parts) {
    if (!options_.allow_truncated_end) fail(offset, "truncated file: ", parts...);
    out_.truncated_at_ = offset;
    finish();
  }

  static std::string printable(std::uint8_t type) {
    static constexpr char kHex[] = "0123456789abcdef";
    if (type >= 0x20 && type < 0x7F) return std::string(1, static_cast<char>(type));
    const char buf[4] = {'\\', 'x', kHex[type >> 4], kHex[type & 0xF]};
    return std::string(buf, sizeof buf);
  }

  void need(std::size_t offset, std::span<const std::uint8_t> p, std::size_t n, char type,
            std::string_view what) const {
    if (p.size() < n)
      fail(offset, "message '", type, "' has ", p.size(), " bytes, ", what, " needs ", n);
  }

  static std::string text(std::span<const std::uint8_t> p) {
    return std::string(reinterpret_cast<const char*>(p.data()), p.size());
  }

  void message(std::size_t off, std::uint8_t type, std::span<const std::uint8_t> p,
               bool in_definitions) {
    switch (type) {
      case 'B': flagBits(off, p); break;
      case 'F': format(off, p); break;
      case 'I': {
        auto [key, value] = keyValue(off, p, 'I');
        out_.info_[key] = std::move(value);
        break;
      }
      case 'M': {
        need(off, p, 1, 'M', "is_continued");
        const bool continued = p[0] != 0;
        auto [key, value] = keyValue(off, p.subspan(1), 'M');
        auto& list = out_.info_multiple_[key];
        if (continued && !list.empty())
          list.back().push_back(std::move(value));
        else
          list.push_back({std::move(value)});
        break;
      }
      case 'P': {
        auto [key, value] = keyValue(off, p, 'P');
        checkParameterType(off, 'P', value);
        if (in_definitions)
          out_.parameters_[key] = std::move(value);
        else
          out_.changed_parameters_.push_back({out_.last_timestamp_us_, key, std::move(value)});
        break;
      }
      case 'Q': {
        need(off, p, 1, 'Q', "default_types");
        const std::uint8_t types = p[0];
        auto [key, value] = keyValue(off, p.subspan(1), 'Q');
        checkParameterType(off, 'Q', value);
        for (int bit = 0; bit < 8; ++bit)
          if (types & (1u << bit)) out_.default_parameters_[bit][key] = value;
        break;
      }
      case 'A': addLogged(off, p); break;
      case 'R': {
        need(off, p, 2, 'R', "msg_id");
        const std::uint16_t id = load<std::uint16_t>(p.data());
        active_.erase(id);
        break;
      }
      case 'D': data(off, p); break;
      case 'L': {
        need(off, p, 9, 'L', "log_level and timestamp");
        out_.logged_messages_.push_back(
            {p[0], std::nullopt, load<std::uint64_t>(p.data() + 1), text(p.subspan(9))});
        break;
      }
      case 'C': {
        need(off, p, 11, 'C', "log_level, tag and timestamp");
        out_.logged_messages_.push_back({p[0], load<std::uint16_t>(p.data() + 1),
                                         load<std::uint64_t>(p.data() + 3), text(p.subspan(11))});
        break;
      }
      case 'S':
        need(off, p, kSyncMagic.size(), 'S', "the sync marker");
        if (!std::equal(kSyncMagic.begin(), kSyncMagic.end(), p.begin()))
          fail(off, "sync message without the sync marker 2F 73 13 20 25 0C BB 12");
        ++out_.sync_count_;
        break;
      case 'O':
        need(off, p, 2, 'O', "duration");
        out_.dropouts_.push_back({out_.last_timestamp_us_, load<std::uint16_t>(p.data())});
        break;
      default: ++out_.unknown_messages_; break;
    }
  }

  void flagBits(std::size_t off, std::span<const std::uint8_t> p) {
    if (off != kFileHeaderBytes)
      fail(off, "the flag bits message 'B' must be the first message (at byte 16)");
    need(off, p, kFlagBitsBytes, 'B', "compat, incompat flags and appended offsets");
    std::copy_n(p.begin(), 8, out_.compat_flags_.begin());
    std::copy_n(p.begin() + 8, 8, out_.incompat_flags_.begin());
    if (out_.incompat_flags_[0] & ~kIncompatDataAppended)
      fail(off, "unknown incompatible flag set in byte 0 (value ", int{out_.incompat_flags_[0]},
           "; only bit 0, data appended, is defined): this log cannot be read");
    for (int i = 1; i < 8; ++i)
      if (out_.incompat_flags_[i] != 0)
        fail(off, "unknown incompatible flag set in byte ", i, ": this log cannot be read");
    if (out_.incompat_flags_[0] & kIncompatDataAppended) {
      std::uint64_t previous = 0;
      for (int i = 0; i < 3; ++i) {
        const std::uint64_t o = load<std::uint64_t>(p.data() + 16 + 8 * i);
        if (o == 0) break;
        const std::size_t after_flags = off + kMessageHeaderBytes + p.size();
        if (o <= previous || o < after_flags || o > b_.size())
          fail(off, "appended offset ", i, " = ", o, " is not increasing, or lies before the flag ",
               "bits end (", after_flags, ") or beyond the ", b_.size(), "-byte file");
        out_.appended_offsets_.push_back(o);
        previous = o;
      }
    }
  }

  std::pair<std::string, ULogValue> keyValue(std::size_t off, std::span<const std::uint8_t> p,
                                             char type) const {
    need(off, p, 1, type, "key_len");
    const std::size_t key_len = p[0];
    need(off, p, 1 + key_len, type, "the key");
    const std::string key = text(p.subspan(1, key_len));
    const std::size_t space = key.find(' ');
    if (space == std::string::npos || space == 0 || space + 1 == key.size())
      fail(off, "message '", type, "': key '", key, "' is not \"type name\"");
    ULogValue v;
    v.type = key.substr(0, space);
    std::string name = key.substr(space + 1);
    const std::span<const std::uint8_t> raw = p.subspan(1 + key_len);
    if (v.type.rfind("char[", 0) == 0) {
      v.value = text(raw);
    } else if (const auto bt = basicType(v.type)) {
      if (raw.size() != bt->size)
        fail(off, "message '", type, "' '", name, "': a ", v.type, " value has ", raw.size(),
             " bytes, not ", bt->size);
      switch (bt->type) {
        case ULogType::kFloat: v.value = static_cast<double>(load<float>(raw.data())); break;
        case ULogType::kDouble: v.value = load<double>(raw.data()); break;
        case ULogType::kUInt64: v.value = load<std::uint64_t>(raw.data()); break;
        case ULogType::kUInt8:
        case ULogType::kUInt16:
        case ULogType::kUInt32:
        case ULogType::kBool:
          v.value = static_cast<std::uint64_t>(loadAsDouble(raw.data(), bt->type));
          break;
        case ULogType::kInt64: v.value = load<std::int64_t>(raw.data()); break;
        default: v.value = static_cast<std::int64_t>(loadAsDouble(raw.data(), bt->type)); break;
      }
    } else {
      v.value = std::vector<std::uint8_t>(raw.begin(), raw.end());
    }
    return {std::move(name), std::move(v)};
  }

  void checkParameterType(std::size_t off, char type, const ULogValue& v) const {
    if (v.type != "int32_t" && v.type != "float")
      fail(off, "parameter message '", type, "' of type ", v.type, " (int32_t or float expected)");
  }

  void format(std::size_t off, std::span<const std::uint8_t> p) {
    const std::string s = text(p);
    const std::size_t colon = s.find(':');
    if (colon == std::string::npos || colon == 0)
      fail(off, "format message 'F' without \"name:\"");
    ULogFormat f;
    f.name = s.substr(0, colon);
    std::size_t i = colon + 1;
    while (i < s.size()) {
      std::size_t semi = s.find(';', i);
      if (semi == std::string::npos) semi = s.size();
      const std::string item = s.substr(i, semi - i);
      i = semi + 1;
      if (item.empty()) continue;
      const std::size_t space = item.find(' ');
      if (space == std::string::npos || space == 0 || space + 1 == item.size())
        fail(off, "format '", f.name, "': field '", item, "' is not \"type name\"");
      ULogFieldDef d;
      std::string type = item.substr(0, space);
      d.name = item.substr(space + 1);
      const std::size_t open = type.find('[');
      if (open != std::string::npos) {
        const std::size_t close = type.find(']', open);
        if (close == std::string::npos || close + 1 != type.size())
          fail(off, "format '", f.name, "': field type '", type, "' has an unclosed '['");
        std::size_t n = 0;
        const auto r = std::from_chars(type.data() + open + 1, type.data() + close, n);
        if (r.ec != std::errc() || r.ptr != type.data() + close || n == 0 || n > kMaxMessageBytes)
          fail(off, "format '", f.name, "': array size in '", type, "' is not 1..", kMaxMessageBytes);
        d.array_size = n;
        type = type.substr(0, open);
      }
      d.type_name = type;
      if (const auto bt = basicType(type)) d.type = bt->type;
      f.fields.push_back(std::move(d));
    }
    sizes_.clear();  // a (re)definition may change the size of any type using it
    out_.formats_[f.name] = std::move(f);
  }

  // Size of a (possibly nested) format in bytes, all fields counted; fails
  // on an undefined or recursive type and beyond kMaxMessageBytes. Memoised,
  // so a chain of nested types costs one visit per type.
  std::size_t formatSize(std::size_t off, const std::string& name, int depth) {
    if (depth > kMaxNestingDepth)
      fail(off, "format '", name, "' nests deeper than ", kMaxNestingDepth, " (recursive type?)");
    if (const auto known = sizes_.find(name); known != sizes_.end()) {
      if (known->second == kInProgress) fail(off, "format '", name, "' contains itself");
      return known->second;
    }
    const auto it = out_.formats_.find(name);
    if (it == out_.formats_.end()) fail(off, "format '", name, "' is not defined");
    sizes_[name] = kInProgress;
    std::size_t total = 0;
    for (const ULogFieldDef& d : it->second.fields) {
      const std::size_t one =
          d.type == ULogType::kNested ? formatSize(off, d.type_name, depth + 1) : ulogTypeSize(d.type);
      total += one * d.array_size;
      if (total > kMaxMessageBytes)
        fail(off, "format '", name, "' is larger than a ULog message can be (", kMaxMessageBytes,
             " bytes)");
    }
    sizes_[name] = total;
    return total;
  }

  void flatten(const std::string& prefix, const std::string& name, std::size_t& offset,
               std::vector<ULogFlatField>& out) {
    for (const ULogFieldDef& d : out_.formats_.at(name).fields) {
      for (std::size_t k = 0; k < d.array_size; ++k) {
        std::string n = prefix + d.name;
        if (d.array_size > 1) {
          n += '[';
          n += std::to_string(k);
          n += ']';
        }
        if (d.type == ULogType::kNested) {
          if (sizes_.at(d.type_name) == 0) break;  // an empty type: no fields, no bytes
          flatten(n + ".", d.type_name, offset, out);
        } else {
          out.push_back({std::move(n), d.type, offset});
          offset += ulogTypeSize(d.type);
        }
      }
    }
  }

  void addLogged(std::size_t off, std::span<const std::uint8_t> p) {
    need(off, p, 3, 'A', "multi_id and msg_id");
    ULogSubscription s;
    s.multi_id = p[0];
    s.msg_id = load<std::uint16_t>(p.data() + 1);
    s.name = text(p.subspan(3));
    if (active_.count(s.msg_id))
      fail(off, "msg_id ", s.msg_id, " subscribed twice (", s.name, ")");
    const std::size_t full = formatSize(off, s.name, 0);
    std::size_t offset = 0;
    flatten("", s.name, offset, s.fields);
    while (!s.fields.empty() && s.fields.back().name.rfind("_padding", 0) == 0) s.fields.pop_back();
    s.message_size = s.fields.empty() ? 0 : s.fields.back().offset + ulogTypeSize(s.fields.back().type);
    const ULogFlatField* ts = s.field("timestamp");
    if (ts == nullptr || ts->type != ULogType::kUInt64)
      fail(off, "topic '", s.name, "' has no uint64_t timestamp field");
    s.timestamp_offset = ts->offset;
    out_.subscriptions_.push_back(std::move(s));
    active_[out_.subscriptions_.back().msg_id] = {out_.subscriptions_.size() - 1, full};
  }

  void data(std::size_t off, std::span<const std::uint8_t> p) {
    need(off, p, 2, 'D', "msg_id");
    const std::uint16_t id = load<std::uint16_t>(p.data());
    const auto it = active_.find(id);
    if (it == active_.end()) fail(off, "data message for msg_id ", id, ", which is not subscribed");
    ULogSubscription& s = out_.subscriptions_[it->second.index];
    const std::size_t n = p.size() - 2;
    if (n < s.message_size || n > it->second.full_size)
      fail(off, "data message of '", s.name, "' has ", n, " bytes, its format ", s.message_size,
           (s.message_size == it->second.full_size ? "" : " (+ trailing padding)"));
    s.data.insert(s.data.end(), p.begin() + 2, p.begin() + 2 + static_cast<std::ptrdiff_t>(s.message_size));
    const std::uint64_t t = load<std::uint64_t>(p.data() + 2 + s.timestamp_offset);
    out_.last_timestamp_us_ = std::max(out_.last_timestamp_us_, t);
  }

  void finish() {
    std::stable_sort(out_.subscriptions_.begin(), out_.subscriptions_.end(),
                     [](const ULogSubscription& a, const ULogSubscription& b) {
                       return a.name != b.name ? a.name < b.name : a.multi_id < b.multi_id;
                     });
  }

  struct Active {
    std::size_t index;      // into out_.subscriptions_
    std::size_t full_size;  // with trailing padding
  };

  std::span<const std::uint8_t> b_;
  ULog& out_;
  ULogOptions options_;
  std::map<std::uint16_t, Active> active_;
  // formatSize's memo; kInProgress marks a type being sized (recursion).
  static constexpr std::size_t kInProgress = static_cast<std::size_t>(-1);
  std::map<std::string, std::size_t> sizes_;
};

ULog ULog::parse(std::span<const std::uint8_t> bytes, std::string source, ULogOptions options) {
  ULog log;
  log.source_ = std::move(source);
  ULogParser(bytes, log, options).run();
  return log;
}

ULog ULog::readFile(const std::string& path, ULogOptions options) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error("ULog::readFile: cannot open '" + path + "': " + std::strerror(errno));
  const std::streamoff size = in.tellg();
  if (size < 0) throw std::runtime_error("ULog::readFile: cannot size '" + path + "'");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size))
    throw std::runtime_error("ULog::readFile: cannot read '" + path + "': " + std::strerror(errno));
  return parse(bytes, path, options);
}

const ULogSubscription& ULog::subscription(std::string_view topic, int multi_id) const {
  for (const ULogSubscription& s : subscriptions_)
    if (s.name == topic && s.multi_id == multi_id) return s;
  std::string names;
  for (const ULogSubscription& s : subscriptions_) {
    if (!names.empty()) names += ", ";
    names += s.name;
    if (s.multi_id != 0) {
      names += ':';
      names += std::to_string(s.multi_id);
    }
  }
  detail::throwInvalid(source_, ": no topic '", topic, "' with multi id ", multi_id,
                       " (topics: ", names, ")");
}

bool ULog::hasTopic(std::string_view topic, int multi_id) const {
  return std::any_of(subscriptions_.begin(), subscriptions_.end(), [&](const ULogSubscription& s) {
    return s.name == topic && s.multi_id == multi_id;
  });
}

ULogSeries ULog::series(std::string_view spec) const {
  const std::size_t dot = spec.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 == spec.size())
    detail::throwInvalid(source_, ": ULog field '", spec, "' is not \"topic.field\"");
  std::string_view topic = spec.substr(0, dot);
  const std::string_view field = spec.substr(dot + 1);
  int multi_id = 0;
  if (const std::size_t colon = topic.find(':'); colon != std::string_view::npos) {
    const auto r = std::from_chars(topic.data() + colon + 1, topic.data() + topic.size(), multi_id);
    if (r.ec != std::errc() || r.ptr != topic.data() + topic.size() || multi_id < 0)
      detail::throwInvalid(source_, ": ULog field '", spec, "': bad multi id after ':'");
    topic = topic.substr(0, colon);
  }
  const ULogSubscription& s = subscription(topic, multi_id);
  const ULogFlatField* f = s.field(field);
  if (f == nullptr) {
    std::string names;
    for (const ULogFlatField& g : s.fields) {
      if (g.name.rfind("_padding", 0) == 0) continue;
      if (!names.empty()) names += ", ";
      names += g.name;
    }
    detail::throwInvalid(source_, ": topic '", topic, "' has no field '", field, "' (fields: ", names,
                         ")");
  }
  ULogSeries out;
  out.name = std::string(spec);
  const std::size_t n = s.size();
  out.t.resize(n);
  out.value.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.t[i] = static_cast<double>(s.timestamp(i)) / kMicrosecondsPerSecond;
    out.value[i] = s.value(i, *f);
  }
  return out;
}

}  // namespace liedyn::ident
