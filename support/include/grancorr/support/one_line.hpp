#pragma once
// The text of an error message as one printable line: both programs' mains print every error
// through it. CLI11 and some readers quote the offending input (a binary file's bytes, a value with
// a newline); the one-line promise of the README must hold whatever the input was.
#include <cstddef>
#include <string>

namespace grancorr::support {

// Control characters (newlines, NUL, escapes) become '?'; a text longer than `max` is cut with
// "...". Bytes >= 0x80 stay (messages contain UTF-8 such as "ξ").
inline std::string one_line(std::string text, std::size_t max = 600) {
  for (char& c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == '\x7f') c = '?';
  if (text.size() > max) text = text.substr(0, max) + "...";
  return text;
}

}  // namespace grancorr::support
