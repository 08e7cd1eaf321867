// liedyn/ident/ulog.hpp — a reader of PX4 ULog files.
//
// The format is PX4's "ULog File Format" (docs.px4.io, dev_log/ulog_file_format;
// there is no Debian package for it, so this reader is liedyn's own):
//   header   16 bytes: magic "ULog" 0x01 0x12 0x35, version (1 byte), timestamp
//            (uint64, microseconds);
//   messages each with a 3-byte header: uint16 msg_size (payload bytes, header
//            excluded), uint8 msg_type, then the payload:
//     'B' flag bits: compat_flags[8], incompat_flags[8], appended_offsets[3]
//         (uint64); if present, the first message. Incompat bit 0 of byte 0 is
//         "data appended"; any other incompatible bit means the file cannot be
//         read, and is an error.
//     'F' format "name:type field;type[N] field;..." (nested types by name);
//     'I' info: uint8 key_len, key "type name", value;
//     'M' multi info: uint8 is_continued, then as 'I';
//     'P' parameter (int32_t or float), as 'I'; in the data section a change;
//     'Q' default parameter: uint8 default_types (bit 0 system, bit 1 current
//         setup), then as 'I';
//     'A' add logged message: uint8 multi_id, uint16 msg_id, message name;
//     'R' remove logged message: uint16 msg_id;
//     'D' data: uint16 msg_id, then the message's fields packed little endian
//         (first field: uint64 timestamp);
//     'L' logging: uint8 log_level ('0'..'7'), uint64 timestamp, text;
//     'C' tagged logging: uint8 log_level, uint16 tag, uint64 timestamp, text;
//     'S' sync: the 8 bytes 2F 73 13 20 25 0C BB 12;
//     'O' dropout: uint16 duration [ms].
// The definitions section ends at the first 'A', 'L' or 'C'.
//
// Field flattening follows pyulog (PX4/pyulog, pyulog/core.py): nested types
// expand to "outer.inner", arrays to "name[i]"; fields named "_padding..." are
// kept in the middle (they occupy bytes) and dropped at the end of a message
// (PX4 does not log trailing padding). messageSize() is the sum of the kept
// fields, the "message size" pyulog's info lists.
//
// Errors: this reader is strict. A truncated or corrupted file — a message
// whose declared size runs past the end of the file, an unknown incompatible
// flag, a format that does not parse or names an undefined or recursive
// type, a data message for an unknown msg_id or with a size other than its
// format's, a bad sync marker, an info value whose size does not match its
// type — is liedyn::InvalidArgument "<source>: byte <offset>: <what>", the
// offset being that of the message's header. Every declared size is checked
// against the bytes that remain before anything is read or allocated, so
// memory stays bounded by the file size whatever the file claims.
// Messages of an unknown type are skipped (the spec's forward compatibility)
// and counted in unknownMessages(). ULogOptions::allow_truncated_end accepts
// a file cut inside its last message (a log whose writer lost power); it is
// off by default, and truncatedAt() then says where.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace liedyn::ident {

/// The basic types of a ULog field; kNested is a field of a named format.
enum class ULogType {
  kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kInt64, kUInt64,
  kFloat, kDouble, kBool, kChar, kNested,
};

/// Size in bytes of a basic type (0 for kNested).
std::size_t ulogTypeSize(ULogType type);

/// A field as declared in a format message ('F').
struct ULogFieldDef {
  std::string type_name;  ///< "float", "uint64_t", or a nested format's name
  ULogType type = ULogType::kNested;
  std::size_t array_size = 1;  ///< N of "type[N]"; 1 when not an array
  std::string name;
};

/// A format message ('F'): a topic's or a nested type's layout.
struct ULogFormat {
  std::string name;
  std::vector<ULogFieldDef> fields;
};

/// One basic-typed element of a flattened message, e.g. "gyro_rad[0]" or
/// "esc[2].esc_rpm".
struct ULogFlatField {
  std::string name;
  ULogType type = ULogType::kUInt8;
  std::size_t offset = 0;  ///< bytes from the start of the message
};

/// A value of an info, multi-info or parameter message.
struct ULogValue {
  std::string type;  ///< as declared: "int32_t", "float", "char[7]", "uint8_t[16]", ...
  std::variant<std::int64_t, std::uint64_t, double, std::string, std::vector<std::uint8_t>> value;
  /// The value printed as pyulog prints it (integers in decimal, floats with
  /// Python's repr-like shortest round-trip, strings as they are).
  std::string toString() const;
  /// Numeric value (integers and floats); InvalidArgument for strings and arrays.
  double toDouble() const;
};

/// A logged text message ('L', or 'C' with a tag).
struct ULogLoggedMessage {
  std::uint8_t level = 0;  ///< the byte as stored: '0' emergency ... '7' debug
  std::optional<std::uint16_t> tag;  ///< only for tagged messages ('C')
  std::uint64_t timestamp_us = 0;
  std::string text;
  /// "EMERGENCY", "ALERT", "CRITICAL", "ERROR", "WARNING", "NOTICE", "INFO",
  /// "DEBUG" (pyulog's names), "UNKNOWN" otherwise.
  std::string_view levelName() const;
};

/// A dropout ('O'): the logger lost `duration_ms` of data after the last
/// data message's timestamp.
struct ULogDropout {
  std::uint64_t timestamp_us = 0;  ///< the last data timestamp seen before it
  std::uint16_t duration_ms = 0;
};

/// A parameter change in the data section ('P' after the definitions).
struct ULogParameterChange {
  std::uint64_t timestamp_us = 0;  ///< the last data timestamp seen before it
  std::string name;
  ULogValue value;
};

/// One subscription ('A'): a topic instance and all its data messages.
struct ULogSubscription {
  std::string name;          ///< topic (format) name
  std::uint8_t multi_id = 0;  ///< instance of a multi-instance topic
  std::uint16_t msg_id = 0;
  std::vector<ULogFlatField> fields;  ///< flattened, trailing padding dropped
  std::size_t message_size = 0;       ///< bytes of one stored message (sum of fields)
  std::size_t timestamp_offset = 0;   ///< offset of the uint64 "timestamp"
  std::vector<std::uint8_t> data;     ///< size() messages of message_size bytes each

  std::size_t size() const { return message_size == 0 ? 0 : data.size() / message_size; }
  /// The flattened field of that name; nullptr when there is none.
  const ULogFlatField* field(std::string_view name) const;
  /// Timestamp of message i [us].
  std::uint64_t timestamp(std::size_t i) const;
  /// Value of `f` in message i, converted to double (bool and char as integers).
  double value(std::size_t i, const ULogFlatField& f) const;
};

/// A field's samples with their times.
struct ULogSeries {
  std::string name;       ///< "topic.field" (with ":multi_id" after the topic when not 0)
  std::vector<double> t;  ///< the message timestamps [s] (microseconds / 1e6, correctly rounded)
  std::vector<double> value;
};

struct ULogOptions {
  /// Accept a file that ends inside its last message: the partial message is
  /// ignored and truncatedAt() gives its offset. Off: that is an error.
  bool allow_truncated_end = false;
};

class ULog {
 public:
  /// Parses a whole ULog held in memory; `source` names it in messages.
  static ULog parse(std::span<const std::uint8_t> bytes, std::string source,
                    ULogOptions options = {});
  /// Reads and parses the file at path (std::runtime_error naming the path
  /// and the system's reason if it cannot be read).
  static ULog readFile(const std::string& path, ULogOptions options = {});

  const std::string& source() const { return source_; }
  std::uint8_t version() const { return version_; }
  std::uint64_t startTimestamp() const { return start_timestamp_us_; }  ///< header [us]
  /// Largest data timestamp seen (the header's when there is no data) [us].
  std::uint64_t lastTimestamp() const { return last_timestamp_us_; }
  const std::array<std::uint8_t, 8>& compatFlags() const { return compat_flags_; }
  const std::array<std::uint8_t, 8>& incompatFlags() const { return incompat_flags_; }
  const std::vector<std::uint64_t>& appendedOffsets() const { return appended_offsets_; }

  const std::map<std::string, ULogFormat>& formats() const { return formats_; }
  /// Every subscription, sorted by (name, multi_id) — including those that
  /// received no data.
  const std::vector<ULogSubscription>& subscriptions() const { return subscriptions_; }
  /// The subscription of that topic and instance; InvalidArgument naming
  /// the topic and listing the topics present when there is none.
  const ULogSubscription& subscription(std::string_view topic, int multi_id = 0) const;
  bool hasTopic(std::string_view topic, int multi_id = 0) const;

  const std::map<std::string, ULogValue>& info() const { return info_; }
  /// Multi-info messages: key -> list of values, each a list of continued parts.
  const std::map<std::string, std::vector<std::vector<ULogValue>>>& infoMultiple() const {
    return info_multiple_;
  }
  /// Parameters of the definitions section.
  const std::map<std::string, ULogValue>& parameters() const { return parameters_; }
  /// Default parameters by default type (0 system, 1 current setup).
  const std::map<int, std::map<std::string, ULogValue>>& defaultParameters() const {
    return default_parameters_;
  }
  const std::vector<ULogParameterChange>& changedParameters() const { return changed_parameters_; }
  /// 'L' and 'C' messages in file order.
  const std::vector<ULogLoggedMessage>& loggedMessages() const { return logged_messages_; }
  const std::vector<ULogDropout>& dropouts() const { return dropouts_; }
  std::size_t syncCount() const { return sync_count_; }
  std::size_t unknownMessages() const { return unknown_messages_; }
  /// Offset of the partial last message (allow_truncated_end only).
  std::optional<std::size_t> truncatedAt() const { return truncated_at_; }

  /// The samples of one field: "topic.field", "topic.array[i]",
  /// "topic.nested.field", with an instance other than 0 written
  /// "topic:1.field". InvalidArgument naming the topic or field (and the
  /// fields there are) when it is not in the log.
  ULogSeries series(std::string_view spec) const;

 private:
  friend class ULogParser;
  std::string source_;
  std::uint8_t version_ = 0;
  std::uint64_t start_timestamp_us_ = 0, last_timestamp_us_ = 0;
  std::array<std::uint8_t, 8> compat_flags_{}, incompat_flags_{};
  std::vector<std::uint64_t> appended_offsets_;
  std::map<std::string, ULogFormat> formats_;
  std::vector<ULogSubscription> subscriptions_;
  std::map<std::string, ULogValue> info_, parameters_;
  std::map<std::string, std::vector<std::vector<ULogValue>>> info_multiple_;
  std::map<int, std::map<std::string, ULogValue>> default_parameters_;
  std::vector<ULogParameterChange> changed_parameters_;
  std::vector<ULogLoggedMessage> logged_messages_;
  std::vector<ULogDropout> dropouts_;
  std::size_t sync_count_ = 0, unknown_messages_ = 0;
  std::optional<std::size_t> truncated_at_;
};

}  // namespace liedyn::ident
