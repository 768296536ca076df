#pragma once
/// Bounded, printable excerpts of user text for error messages. A message names what and where;
/// it must not echo a 10 MB key or value back, nor control characters that a terminal would act on
/// or that would cut a C string (NUL).
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace para {

/// Bytes of user text kept in a message.
inline constexpr std::size_t kExcerptBytes = 80;

/// `text` for a message: control characters and DEL written as \xNN; longer than `max_bytes`, its
/// first `max_bytes` bytes (cut at a UTF-8 character boundary) and "... (N bytes)".
inline std::string excerpt(std::string_view text, std::size_t max_bytes = kExcerptBytes) {
  std::size_t keep = text.size();
  if (keep > max_bytes) {
    keep = max_bytes;
    while (keep > 0 && (static_cast<unsigned char>(text[keep]) & 0xC0) == 0x80) --keep;
  }
  std::string out;
  out.reserve(keep + 24);
  for (std::size_t i = 0; i < keep; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (keep < text.size()) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

/// `names` joined with ", ", at most `max_names` of them (then "... (N in all)"); "(none)" if empty.
inline std::string join_names(const std::vector<std::string>& names, std::size_t max_names = 20) {
  if (names.empty()) return "(none)";
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < max_names; ++i) out += (i ? ", " : "") + excerpt(names[i]);
  if (names.size() > max_names) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out;
}

/// A whole message bounded to `max_bytes`: its start (what and where come first) and its end,
/// the middle replaced by "[... N bytes cut ...]". The last line of defence; the places that
/// quote user text use excerpt().
inline std::string bounded_message(std::string text, std::size_t max_bytes = 4096) {
  if (text.size() <= max_bytes) return text;
  auto boundary = [&](std::size_t i) {
    while (i > 0 && i < text.size() && (static_cast<unsigned char>(text[i]) & 0xC0) == 0x80) --i;
    return i;
  };
  const std::size_t head = boundary(max_bytes * 3 / 4);
  const std::size_t tail = boundary(text.size() - max_bytes / 4);
  return text.substr(0, head) + " [... " + std::to_string(tail - head) + " bytes cut ...] " +
         text.substr(tail);
}

}  // namespace para
