#include "status_letters.hpp"

#include <fmt/format.h>

namespace cubed::cubestat {

std::string status_letters(uint32_t status) {
  std::string s;
  s.reserve(kStatusLetters.size());
  for (const StatusLetter& l : kStatusLetters) s.push_back((status & l.bit) ? l.letter : '.');
  return s;
}

std::string status_set_letters(uint32_t status) {
  std::string s;
  for (const StatusLetter& l : kStatusLetters) {
    if (status & l.bit) s.push_back(l.letter);
  }
  if (status & ~kLetteredBits) s.push_back('+');
  return s.empty() ? std::string("-") : s;
}

std::string status_column(uint32_t status) { return fmt::format("{} 0x{:04x}", status_letters(status), status); }

}  // namespace cubed::cubestat
