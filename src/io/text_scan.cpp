#include "io/text_scan.hpp"

#include <array>
#include <charconv>

namespace crust::io {

bool parse_double(std::string_view token, double& value) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-' && token[1] != '+') {
    token.remove_prefix(1);
  }
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  return ec == std::errc() && ptr == end;
}

bool parse_uint(std::string_view token, std::uint64_t& value) {
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  return ec == std::errc() && ptr == end && !token.empty();
}

std::string number_text(double value) {
  std::array<char, 32> chars;
  char* end = std::to_chars(chars.data(), chars.data() + chars.size(), value).ptr;
  return std::string(chars.data(), end);
}

LineReader::LineReader(std::string_view data, std::size_t first_line_number)
    : data_(data), line_number_(first_line_number - 1) {
  if (first_line_number == 1 && data_.starts_with("\xEF\xBB\xBF")) pos_ = 3;
}

bool LineReader::next(std::string_view& line) {
  if (pos_ >= data_.size()) return false;
  std::size_t end = data_.find('\n', pos_);
  if (end == std::string_view::npos) end = data_.size();
  line = data_.substr(pos_, end - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = end + 1;
  ++line_number_;
  return true;
}

bool LineReader::rest_is_blank() const {
  return pos_ >= data_.size() ||
         data_.find_first_not_of(" \t\v\f\r\n", pos_) == std::string_view::npos;
}

bool Fields::next(std::string_view& field) {
  const std::size_t begin = line_.find_first_not_of(seps_, pos_);
  if (begin == std::string_view::npos) {
    pos_ = line_.size();
    return false;
  }
  std::size_t end = line_.find_first_of(seps_, begin);
  if (end == std::string_view::npos) end = line_.size();
  field = line_.substr(begin, end - begin);
  pos_ = end;
  return true;
}

std::size_t Fields::count() const {
  Fields all(line_, seps_);
  std::size_t n = 0;
  for (std::string_view f; all.next(f);) ++n;
  return n;
}

std::string_view trim(std::string_view line) {
  const std::size_t begin = line.find_first_not_of(kWhitespace);
  if (begin == std::string_view::npos) return {};
  const std::size_t end = line.find_last_not_of(kWhitespace);
  return line.substr(begin, end - begin + 1);
}

}  // namespace crust::io
