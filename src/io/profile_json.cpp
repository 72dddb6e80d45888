#include "wetcd/io/profile_json.hpp"

#include <cmath>
#include <cstdio>
#include <ostream>

#include "wetcd/io/atomic_file.hpp"

namespace wetcd::io {

namespace {

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (unsigned char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          char escape[8];
          std::snprintf(escape, sizeof escape, "\\u%04x", c);
          out += escape;
        } else {
          out += static_cast<char>(c);  // UTF-8 bytes pass through unchanged
        }
    }
  }
  return out + "\"";
}

std::string json_number(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

}  // namespace

void write_profile_json(const std::string& path, int ranks, std::uint64_t steps,
                        std::uint64_t contact_updates,
                        const std::vector<std::pair<std::string, double>>& stages,
                        const std::vector<std::pair<std::string, std::uint64_t>>& counters,
                        const std::vector<std::pair<std::string, std::vector<std::uint64_t>>>& per_rank) {
  std::string text = "{\n  \"ranks\": " + std::to_string(ranks) +
                     ",\n  \"steps\": " + std::to_string(steps) +
                     ",\n  \"contact_updates\": " + std::to_string(contact_updates);
  for (const auto& [name, value] : counters) text += ",\n  " + json_string(name) + ": " + std::to_string(value);
  for (const auto& [name, values] : per_rank) {
    text += ",\n  " + json_string(name) + ": [";
    for (std::size_t r = 0; r < values.size(); ++r) text += (r > 0 ? ", " : "") + std::to_string(values[r]);
    text += "]";
  }
  text += ",\n  \"stages\": {";
  for (std::size_t i = 0; i < stages.size(); ++i) {
    if (i > 0) text += ',';
    text += "\n    " + json_string(stages[i].first) + ": " + json_number(stages[i].second);
  }
  text += stages.empty() ? "}\n}\n" : "\n  }\n}\n";

  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace wetcd::io
