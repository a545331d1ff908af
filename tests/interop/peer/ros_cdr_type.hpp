// A Fast DDS TopicDataType that (de)serialises a ROS 2 message the way rmw_fastrtps does.
//
// rmw_fastrtps_shared_cpp::TypeSupport registers the type under its DDS name
// ("pkg::msg::dds_::Name_"), switches off XTypes type objects and type information (matching is
// by type name only), and (de)serialises with eprosima::fastcdr::Cdr in DDS_CDR mode: a 4-byte
// encapsulation header (0x00 0x01 = CDR little endian, XCDR1, options 0x0000) followed by the
// fields in declaration order, each aligned to its own size relative to the end of the header.
//
// A message whose members are primitives, strings and nested messages serialises in XCDR1
// (final extensibility) exactly as the flat sequence of its primitive leaves, because a nested
// struct adds no header and no padding of its own. So this peer describes a message by its
// flattened leaf types ("i32,u32,str,f64,f64" for sensor_msgs/FluidPressure) and is written once
// for every message type the tests exchange. The leaf list is derived by the Python test from
// the .msg definition; the byte layout is Fast CDR's, independent of the Python side.
//
// Values travel as text: the publisher parses them, the listener prints them as JSON (doubles
// with 17 significant digits, floats with 9, so that the values round-trip exactly).
#pragma once

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

namespace boomstab_interop {

enum class Leaf { kBool, kI8, kU8, kI16, kU16, kI32, kU32, kI64, kU64, kF32, kF64, kStr };

inline Leaf parse_leaf(const std::string& name) {
  static const struct { const char* name; Leaf leaf; } kTable[] = {
      {"bool", Leaf::kBool}, {"i8", Leaf::kI8},   {"u8", Leaf::kU8},   {"i16", Leaf::kI16},
      {"u16", Leaf::kU16},   {"i32", Leaf::kI32}, {"u32", Leaf::kU32}, {"i64", Leaf::kI64},
      {"u64", Leaf::kU64},   {"f32", Leaf::kF32}, {"f64", Leaf::kF64}, {"str", Leaf::kStr},
  };
  for (const auto& entry : kTable) {
    if (name == entry.name) return entry.leaf;
  }
  throw std::invalid_argument("unknown leaf type '" + name + "'");
}

// "raw" (no leaves): the listener takes samples of any type undecoded and prints their bytes.
inline std::vector<Leaf> parse_leaves(const std::string& spec) {
  std::vector<Leaf> leaves;
  if (spec == "raw") return leaves;
  std::stringstream stream(spec);
  std::string item;
  while (std::getline(stream, item, ',')) leaves.push_back(parse_leaf(item));
  if (leaves.empty()) throw std::invalid_argument("empty leaf list (say raw)");
  return leaves;
}

inline std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::stringstream stream(text);
  while (std::getline(stream, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

// One sample: the textual value of every leaf, in order.
struct Sample {
  std::vector<std::string> values;
};

inline std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (unsigned char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof(escaped), "\\u%04x", c);
      out += escaped;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

inline std::string json_double(double value, int digits) {
  if (std::isnan(value)) return "NaN";  // Python's json module reads NaN and Infinity
  if (std::isinf(value)) return value > 0 ? "Infinity" : "-Infinity";
  char text[40];
  std::snprintf(text, sizeof(text), "%.*g", digits, value);
  return text;
}

class RosCdrType : public eprosima::fastdds::dds::TopicDataType {
 public:
  RosCdrType(const std::string& dds_type_name, std::vector<Leaf> leaves)
      : leaves_(std::move(leaves)) {
    setName(dds_type_name.c_str());
    m_isGetKeyDefined = false;  // ROS topics are keyless
    auto_fill_type_object(false);       // as rmw_fastrtps_shared_cpp::TypeSupport()
    auto_fill_type_information(false);
    m_typeSize = 4 + 64 * static_cast<uint32_t>(leaves_.size()) + 1024;  // bound for the pool
  }

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto* sample = static_cast<const Sample*>(data);
    if (leaves_.empty() || sample->values.size() != leaves_.size()) return false;
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload->data),
                                         payload->max_size);
    eprosima::fastcdr::Cdr ser(buffer, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS,
                               eprosima::fastcdr::Cdr::DDS_CDR);
    try {
      ser.serialize_encapsulation();
      for (size_t i = 0; i < leaves_.size(); ++i) write_leaf(ser, leaves_[i], sample->values[i]);
    } catch (const std::exception& error) {
      std::fprintf(stderr, "serialize failed: %s\n", error.what());
      return false;
    }
    payload->encapsulation = CDR_LE;
    payload->length = static_cast<uint32_t>(ser.getSerializedDataLength());
    return true;
  }

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    auto* sample = static_cast<Sample*>(data);
    last_payload_.assign(payload->data, payload->data + payload->length);
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload->data),
                                         payload->length);
    eprosima::fastcdr::Cdr deser(buffer, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS,
                                 eprosima::fastcdr::Cdr::DDS_CDR);
    sample->values.clear();
    if (leaves_.empty()) return true;  // raw: bytes only
    try {
      deser.read_encapsulation();  // takes the byte order from the header
      for (Leaf leaf : leaves_) sample->values.push_back(read_leaf(deser, leaf));
    } catch (const std::exception& error) {
      std::fprintf(stderr, "deserialize failed: %s\n", error.what());
      return false;
    }
    return true;
  }

  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto* sample = static_cast<const Sample*>(data);
    return [this, sample]() -> uint32_t {
      size_t offset = 0;  // relative to the end of the encapsulation header
      for (size_t i = 0; i < leaves_.size(); ++i) {
        const size_t size = leaf_size(leaves_[i]);
        const size_t align = leaves_[i] == Leaf::kStr ? 4 : size;
        offset = (offset + align - 1) / align * align;
        offset += leaves_[i] == Leaf::kStr ? 4 + sample->values[i].size() + 1 : size;
      }
      return static_cast<uint32_t>(4 + offset);
    };
  }

  void* createData() override { return new Sample(); }
  void deleteData(void* data) override { delete static_cast<Sample*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override {
    return false;
  }

  // The JSON array of a sample's values, with numbers as numbers.
  std::string to_json(const Sample& sample) const {
    std::string out = "[";
    for (size_t i = 0; i < sample.values.size(); ++i) {
      if (i) out += ",";
      out += leaves_[i] == Leaf::kStr ? json_string(sample.values[i]) : sample.values[i];
    }
    return out + "]";
  }

  // Hex of the last payload deserialize() saw (encapsulation header included).
  std::string last_payload_hex() const {
    std::string out;
    char byte[3];
    for (unsigned char c : last_payload_) {
      std::snprintf(byte, sizeof(byte), "%02x", c);
      out += byte;
    }
    return out;
  }

 private:
  static size_t leaf_size(Leaf leaf) {
    switch (leaf) {
      case Leaf::kBool: case Leaf::kI8: case Leaf::kU8: return 1;
      case Leaf::kI16: case Leaf::kU16: return 2;
      case Leaf::kI32: case Leaf::kU32: case Leaf::kF32: case Leaf::kStr: return 4;
      case Leaf::kI64: case Leaf::kU64: case Leaf::kF64: return 8;
    }
    return 8;
  }

  static void write_leaf(eprosima::fastcdr::Cdr& ser, Leaf leaf, const std::string& text) {
    const char* c_text = text.c_str();
    switch (leaf) {
      case Leaf::kBool:
        if (text != "true" && text != "false") throw std::invalid_argument("bool: " + text);
        ser.serialize(text == "true");
        break;
      case Leaf::kI8: ser.serialize(static_cast<int8_t>(std::strtoll(c_text, nullptr, 10))); break;
      case Leaf::kU8: ser.serialize(static_cast<uint8_t>(std::strtoull(c_text, nullptr, 10))); break;
      case Leaf::kI16: ser.serialize(static_cast<int16_t>(std::strtoll(c_text, nullptr, 10))); break;
      case Leaf::kU16:
        ser.serialize(static_cast<uint16_t>(std::strtoull(c_text, nullptr, 10)));
        break;
      case Leaf::kI32: ser.serialize(static_cast<int32_t>(std::strtoll(c_text, nullptr, 10))); break;
      case Leaf::kU32:
        ser.serialize(static_cast<uint32_t>(std::strtoull(c_text, nullptr, 10)));
        break;
      case Leaf::kI64: ser.serialize(static_cast<int64_t>(std::strtoll(c_text, nullptr, 10))); break;
      case Leaf::kU64:
        ser.serialize(static_cast<uint64_t>(std::strtoull(c_text, nullptr, 10)));
        break;
      case Leaf::kF32: ser.serialize(std::strtof(c_text, nullptr)); break;
      case Leaf::kF64: ser.serialize(std::strtod(c_text, nullptr)); break;
      case Leaf::kStr: ser.serialize(text); break;  // uint32 length incl. NUL, bytes, NUL
    }
  }

  static std::string read_leaf(eprosima::fastcdr::Cdr& deser, Leaf leaf) {
    switch (leaf) {
      case Leaf::kBool: { bool v; deser.deserialize(v); return v ? "true" : "false"; }
      case Leaf::kI8: { int8_t v; deser.deserialize(v); return std::to_string(v); }
      case Leaf::kU8: { uint8_t v; deser.deserialize(v); return std::to_string(v); }
      case Leaf::kI16: { int16_t v; deser.deserialize(v); return std::to_string(v); }
      case Leaf::kU16: { uint16_t v; deser.deserialize(v); return std::to_string(v); }
      case Leaf::kI32: { int32_t v; deser.deserialize(v); return std::to_string(v); }
      case Leaf::kU32: { uint32_t v; deser.deserialize(v); return std::to_string(v); }
      case Leaf::kI64: { int64_t v; deser.deserialize(v); return std::to_string(v); }
      case Leaf::kU64: { uint64_t v; deser.deserialize(v); return std::to_string(v); }
      case Leaf::kF32: { float v; deser.deserialize(v); return json_double(v, 9); }
      case Leaf::kF64: { double v; deser.deserialize(v); return json_double(v, 17); }
      case Leaf::kStr: { std::string v; deser.deserialize(v); return v; }
    }
    return "";
  }

  std::vector<Leaf> leaves_;
  std::vector<unsigned char> last_payload_;
};

}  // namespace boomstab_interop
