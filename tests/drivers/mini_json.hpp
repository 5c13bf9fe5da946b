// A tiny JSON reader for the protocol-vector files (test code: heap allowed here). Numbers keep their text so
// integers up to 2^64 and floats both survive exactly.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace cella::test {

// The firmware flags (-fno-exceptions) reach the tests too: a malformed file aborts.
[[noreturn]] inline void json_fail(const std::string& why) {
  std::fprintf(stderr, "json: %s\n", why.c_str());
  std::abort();
}

struct Json {
  enum class Kind { Null, Bool, Number, String, Array, Object } kind = Kind::Null;
  bool boolean = false;
  std::string text;  // number text or string value
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> members;

  bool has(const std::string& k) const {
    for (auto& m : members)
      if (m.first == k) return true;
    return false;
  }
  const Json& operator[](const std::string& k) const {
    for (auto& m : members)
      if (m.first == k) return m.second;
    json_fail("json: no key " + k);
  }
  const Json& operator[](std::size_t i) const { return items.at(i); }
  std::size_t size() const { return kind == Kind::Array ? items.size() : members.size(); }
  bool is_null() const { return kind == Kind::Null; }
  double num() const {
    if (kind == Kind::String && text == "NaN") return std::strtod("nan", nullptr);
    if (kind != Kind::Number) json_fail("json: not a number");
    return std::strtod(text.c_str(), nullptr);
  }
  float f32() const { return static_cast<float>(num()); }
  std::int64_t i64() const { return std::strtoll(text.c_str(), nullptr, 10); }
  std::uint64_t u64() const { return std::strtoull(text.c_str(), nullptr, 10); }
  const std::string& str() const { return text; }
};

class JsonReader {
 public:
  explicit JsonReader(std::string s) : s_(std::move(s)) {}
  Json parse() {
    Json v = value();
    ws();
    if (i_ != s_.size()) json_fail("json: trailing data");
    return v;
  }

 private:
  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t')) ++i_;
  }
  char peek() {
    ws();
    if (i_ >= s_.size()) json_fail("json: eof");
    return s_[i_];
  }
  void expect(char c) {
    if (peek() != c) json_fail(std::string("json: expected ") + c);
    ++i_;
  }
  std::string string_lit() {
    expect('"');
    std::string out;
    while (s_.at(i_) != '"') {
      char c = s_[i_++];
      if (c == '\\') {
        char e = s_.at(i_++);
        switch (e) {
          case 'n':
            out += '\n';
            break;
          case 't':
            out += '\t';
            break;
          case 'u':
            out += '?';
            i_ += 4;
            break;
          default:
            out += e;
        }
      } else {
        out += c;
      }
    }
    ++i_;
    return out;
  }
  Json value() {
    Json v;
    char c = peek();
    if (c == '{') {
      v.kind = Json::Kind::Object;
      ++i_;
      if (peek() == '}') {
        ++i_;
        return v;
      }
      for (;;) {
        std::string k = string_lit();
        expect(':');
        v.members.emplace_back(k, value());
        if (peek() == ',') {
          ++i_;
          continue;
        }
        expect('}');
        return v;
      }
    }
    if (c == '[') {
      v.kind = Json::Kind::Array;
      ++i_;
      if (peek() == ']') {
        ++i_;
        return v;
      }
      for (;;) {
        v.items.push_back(value());
        if (peek() == ',') {
          ++i_;
          continue;
        }
        expect(']');
        return v;
      }
    }
    if (c == '"') {
      v.kind = Json::Kind::String;
      v.text = string_lit();
      return v;
    }
    if (s_.compare(i_, 4, "true") == 0) {
      i_ += 4;
      v.kind = Json::Kind::Bool;
      v.boolean = true;
      return v;
    }
    if (s_.compare(i_, 5, "false") == 0) {
      i_ += 5;
      v.kind = Json::Kind::Bool;
      return v;
    }
    if (s_.compare(i_, 4, "null") == 0) {
      i_ += 4;
      return v;
    }
    v.kind = Json::Kind::Number;
    std::size_t j = i_;
    while (j < s_.size() && std::string("+-0123456789.eE").find(s_[j]) != std::string::npos) ++j;
    if (j == i_) json_fail("json: bad value");
    v.text = s_.substr(i_, j - i_);
    i_ = j;
    return v;
  }
  std::string s_;
  std::size_t i_ = 0;
};

inline Json load_json(const std::string& path) {
  std::ifstream f(path);
  if (!f) json_fail("cannot open " + path);
  std::stringstream ss;
  ss << f.rdbuf();
  return JsonReader(ss.str()).parse();
}

inline std::vector<std::uint8_t> from_hex(const std::string& h) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i + 1 < h.size(); i += 2)
    out.push_back(static_cast<std::uint8_t>(std::stoul(h.substr(i, 2), nullptr, 16)));
  return out;
}

inline std::string to_hex(const std::uint8_t* p, std::size_t n) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += d[p[i] >> 4];
    s += d[p[i] & 15];
  }
  return s;
}

inline std::string vectors_dir() {
  return std::string(CELLA_SHARED_DIR) + "/protocol-vectors";
}

}  // namespace cella::test
