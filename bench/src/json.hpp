#pragma once
// Minimal JSON writing helpers (numbers, strings, arrays, order statistics).

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "bench_common.hpp"

namespace bench::json {

inline std::string str(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "\"";
}

inline std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream o;
  o.precision(10);
  o << x;
  return o.str();
}

inline std::string boolean(bool b) { return b ? "true" : "false"; }

inline std::string summary(const Summary& s) {
  return "{\"count\": " + std::to_string(s.count) + ", \"median\": " + num(s.median) +
         ", \"q1\": " + num(s.q1) + ", \"q3\": " + num(s.q3) + ", \"min\": " + num(s.min) +
         ", \"max\": " + num(s.max) + "}";
}

template <typename T>
std::string numbers(const T& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < static_cast<std::size_t>(v.size()); ++i)
    out += (i ? ", " : "") + num(static_cast<double>(v[i]));
  return out + "]";
}

inline std::string strings(const std::vector<std::string>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + str(v[i]);
  return out + "]";
}

}  // namespace bench::json
