#include "isph/io/json_reader.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "isph/core/errors.hpp"

namespace isph {

namespace {

constexpr int kMaxDepth = 200;

class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : s_(text), source_(source) {}

  toml::table document() {
    space();
    if (peek() != '{') fail("expected a JSON object");
    toml::table t = object(0);
    space();
    if (at_ < s_.size()) fail("text after the object");
    return t;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    std::size_t line = 1;
    for (std::size_t i = 0; i < at_ && i < s_.size(); ++i) line += s_[i] == '\n';
    throw InputError(fmt::format("{}:{}: not valid JSON: {}", source_, line, what));
  }
  char peek() const { return at_ < s_.size() ? s_[at_] : '\0'; }
  void expect(char c) {
    if (peek() != c) fail(fmt::format("expected '{}'", c));
    ++at_;
  }
  void space() {
    while (at_ < s_.size() &&
           (s_[at_] == ' ' || s_[at_] == '\t' || s_[at_] == '\n' || s_[at_] == '\r'))
      ++at_;
  }
  bool word(std::string_view w) {
    if (s_.substr(at_, w.size()) != w) return false;
    at_ += w.size();
    return true;
  }

  // A value, handed to `put` as its own type (nothing for null).
  template <class Put>
  void value(int depth, Put&& put) {
    if (depth > kMaxDepth) fail("nested too deep");
    space();
    const char c = peek();
    if (c == '{') {
      put(object(depth + 1));
    } else if (c == '[') {
      put(array(depth + 1));
    } else if (c == '"') {
      put(string());
    } else if (word("true")) {
      put(true);
    } else if (word("false")) {
      put(false);
    } else if (word("null")) {
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      number(put);
    } else {
      fail("expected a value");
    }
  }

  toml::table object(int depth) {
    expect('{');
    toml::table t;
    space();
    if (peek() == '}') {
      ++at_;
      return t;
    }
    for (;;) {
      space();
      if (peek() != '"') fail("expected a key (a string)");
      const std::string key = string();
      space();
      expect(':');
      value(depth, [&](auto&& v) { t.insert_or_assign(key, std::move(v)); });
      space();
      if (peek() == ',') {
        ++at_;
        continue;
      }
      expect('}');
      return t;
    }
  }

  toml::array array(int depth) {
    expect('[');
    toml::array a;
    space();
    if (peek() == ']') {
      ++at_;
      return a;
    }
    for (;;) {
      value(depth, [&](auto&& v) { a.push_back(std::move(v)); });
      space();
      if (peek() == ',') {
        ++at_;
        continue;
      }
      expect(']');
      return a;
    }
  }

  unsigned hex4() {
    if (at_ + 4 > s_.size()) fail("a cut \\u escape");
    unsigned v = 0;
    const auto [end, ec] = std::from_chars(s_.data() + at_, s_.data() + at_ + 4, v, 16);
    if (ec != std::errc() || end != s_.data() + at_ + 4) fail("a bad \\u escape");
    at_ += 4;
    return v;
  }

  static void utf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  std::string string() {
    expect('"');
    std::string out;
    for (;;) {
      if (at_ >= s_.size()) fail("a string that does not end");
      const char c = s_[at_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("a control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (at_ >= s_.size()) fail("a string that does not end");
      switch (const char e = s_[at_++]) {
        case '"':
        case '\\':
        case '/':
          out += e;
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          unsigned cp = hex4();
          if (cp >= 0xD800 && cp < 0xDC00) {  // a surrogate pair
            if (!word("\\u")) fail("a lone surrogate in a \\u escape");
            const unsigned low = hex4();
            if (low < 0xDC00 || low >= 0xE000) fail("a lone surrogate in a \\u escape");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
          } else if (cp >= 0xDC00 && cp < 0xE000) {
            fail("a lone surrogate in a \\u escape");
          }
          utf8(out, cp);
          break;
        }
        default:
          fail(fmt::format("an unknown escape \\{}", e));
      }
    }
  }

  template <class Put>
  void number(Put&& put) {
    const std::size_t begin = at_;
    bool integer = true;
    if (peek() == '-') ++at_;
    auto digits = [&] {
      const std::size_t from = at_;
      while (peek() >= '0' && peek() <= '9') ++at_;
      if (at_ == from) fail("a number without digits");
    };
    if (peek() == '0')
      ++at_;
    else
      digits();
    if (peek() == '.') {
      integer = false;
      ++at_;
      digits();
    }
    if (peek() == 'e' || peek() == 'E') {
      integer = false;
      ++at_;
      if (peek() == '+' || peek() == '-') ++at_;
      digits();
    }
    const std::string text(s_.substr(begin, at_ - begin));
    if (integer) {
      std::int64_t v = 0;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      if (ec == std::errc() && end == text.data() + text.size()) return put(v);
    }
    put(std::strtod(text.c_str(), nullptr));  // beyond a double's range: +-inf
  }

  std::string_view s_;
  const std::string& source_;
  std::size_t at_ = 0;
};

}  // namespace

toml::table read_json_object(std::string_view text, const std::string& source) {
  return Parser(text, source).document();
}

toml::table read_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot read: {}", path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("{}: cannot read: {}", path, std::strerror(errno)));
  return read_json_object(text.str(), path);
}

}  // namespace isph
