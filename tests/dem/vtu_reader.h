#pragma once
// A small reader of the .vtu files crosscut writes, for tests: every <DataArray> and
// <Array> with its section, type and values, from ascii or from inline binary (base64 of
// a UInt64 byte count and the little-endian values). Written from the VTK XML format's
// description, not from our writer, so that a test can catch the writer's mistakes.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace dem::vtu {

struct VtuArray {
  std::string section;  // FieldData, PointData, CellData, Points or Cells
  std::string type;     // Float64, Int32, UInt32, Int64, UInt8 or String
  std::string format;   // ascii or binary
  int components = 1;
  std::vector<double> values;        // a numeric array's values, flattened
  std::vector<std::string> strings;  // a String array's strings
  size_t tuples() const { return type == "String" ? strings.size() : values.size() / components; }
};

struct VtuFile {
  std::string header_type;  // of the VTKFile element ("" when absent)
  size_t points = 0, cells = 0;
  std::map<std::string, VtuArray> arrays;  // by name (names are unique in our files)
  bool has(const std::string& name) const { return arrays.count(name) > 0; }
  const VtuArray& at(const std::string& name) const { return arrays.at(name); }
};

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::map<std::string, std::string> Attributes(const std::string& tag) {
  std::map<std::string, std::string> out;
  static const std::regex kAttribute(R"re(([A-Za-z_]+)="([^"]*)")re");
  for (auto it = std::sregex_iterator(tag.begin(), tag.end(), kAttribute);
       it != std::sregex_iterator(); ++it) {
    out[(*it)[1]] = (*it)[2];
  }
  return out;
}

inline std::string DecodeBase64(const std::string& text) {
  std::string out;
  uint32_t bits = 0;
  int count = 0;
  for (char c : text) {
    int v;
    if (c >= 'A' && c <= 'Z')
      v = c - 'A';
    else if (c >= 'a' && c <= 'z')
      v = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      v = c - '0' + 52;
    else if (c == '+')
      v = 62;
    else if (c == '/')
      v = 63;
    else
      continue;  // padding and white space
    bits = bits << 6 | static_cast<uint32_t>(v);
    count += 6;
    if (count >= 8) {
      count -= 8;
      out.push_back(static_cast<char>((bits >> count) & 0xff));
    }
  }
  return out;
}

template <typename T>
void AppendAs(const std::string& bytes, std::vector<double>& values) {
  for (size_t k = 0; k + sizeof(T) <= bytes.size(); k += sizeof(T)) {
    T v;
    std::memcpy(&v, bytes.data() + k, sizeof(T));
    values.push_back(static_cast<double>(v));
  }
}

inline void DecodeArray(const std::string& body, VtuArray& a) {
  std::string bytes;
  if (a.format == "binary") {
    const std::string raw = DecodeBase64(body);
    uint64_t size = 0;
    if (raw.size() < sizeof size) {
      ADD_FAILURE() << "binary array shorter than its header";
      return;
    }
    std::memcpy(&size, raw.data(), sizeof size);
    bytes = raw.substr(sizeof size);
    EXPECT_EQ(size, bytes.size()) << "header byte count against the data that follows it";
  } else if (a.type == "String") {
    std::istringstream in(body);
    int c;
    while (in >> c) bytes.push_back(static_cast<char>(c));
  }
  if (a.type == "String") {
    std::string current;
    for (char c : bytes) {
      if (c == '\0') {
        a.strings.push_back(current);
        current.clear();
      } else {
        current.push_back(c);
      }
    }
    EXPECT_TRUE(current.empty()) << "a String array's last string lacks its 0 byte";
    return;
  }
  if (a.format == "ascii") {
    std::istringstream in(body);
    double v;
    while (in >> v) a.values.push_back(v);
    return;
  }
  if (a.type == "Float64")
    AppendAs<double>(bytes, a.values);
  else if (a.type == "Int32")
    AppendAs<int32_t>(bytes, a.values);
  else if (a.type == "UInt32")
    AppendAs<uint32_t>(bytes, a.values);
  else if (a.type == "Int64")
    AppendAs<int64_t>(bytes, a.values);
  else if (a.type == "UInt8")
    AppendAs<uint8_t>(bytes, a.values);
  else
    ADD_FAILURE() << "unknown type " << a.type;
}

inline VtuFile ReadVtu(const std::string& path) {
  const std::string text = ReadText(path);
  VtuFile file;
  EXPECT_NE(text.find("</VTKFile>"), std::string::npos) << path << " is incomplete";
  std::string section;
  size_t at = 0;
  while ((at = text.find('<', at)) != std::string::npos) {
    const size_t end = text.find('>', at);
    if (end == std::string::npos) break;
    const std::string tag = text.substr(at + 1, end - at - 1);
    at = end + 1;
    const std::string name = tag.substr(0, tag.find_first_of(" \n/"));
    const std::map<std::string, std::string> attributes = Attributes(tag);
    if (name == "VTKFile") {
      if (attributes.count("header_type")) file.header_type = attributes.at("header_type");
    } else if (name == "Piece") {
      file.points = std::stoul(attributes.at("NumberOfPoints"));
      file.cells = std::stoul(attributes.at("NumberOfCells"));
    } else if (name == "FieldData" || name == "PointData" || name == "CellData" ||
               name == "Points" || name == "Cells") {
      section = name;
    } else if (name == "DataArray" || name == "Array") {
      VtuArray a;
      a.section = section;
      a.type = attributes.at("type");
      a.format = attributes.at("format");
      if (attributes.count("NumberOfComponents"))
        a.components = std::stoi(attributes.at("NumberOfComponents"));
      const std::string close = "</" + name + ">";
      const size_t body_end = text.find(close, at);
      DecodeArray(text.substr(at, body_end - at), a);
      if (attributes.count("NumberOfTuples")) {
        EXPECT_EQ(a.tuples(), std::stoul(attributes.at("NumberOfTuples"))) << attributes.at("Name");
      }
      EXPECT_EQ(file.arrays.count(attributes.at("Name")), 0u)
          << "two arrays " << attributes.at("Name");
      file.arrays[attributes.at("Name")] = std::move(a);
      at = body_end + close.size();
    }
  }
  return file;
}

// The file names of a .pvd collection's frames, in order.
inline std::vector<std::string> PvdFiles(const std::string& path) {
  std::vector<std::string> files;
  const std::string text = ReadText(path);
  static const std::regex kFile(R"re(file="([^"]*)")re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kFile);
       it != std::sregex_iterator(); ++it) {
    files.push_back((*it)[1]);
  }
  return files;
}

}  // namespace dem::vtu
