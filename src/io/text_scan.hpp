// Internal: scanning text held in memory, line by line and field by field, without iostreams.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace crust::io {

/// Parses the whole of `token` as a double (std::from_chars; a leading '+' is accepted,
/// "nan" and "inf" give non-finite values). False when anything is left over.
bool parse_double(std::string_view token, double& value);

/// Parses the whole of `token` as an unsigned decimal integer.
bool parse_uint(std::string_view token, std::uint64_t& value);

/// `value` in shortest round-trip form, for messages.
std::string number_text(double value);

/// Lines of a buffer; '\n' or "\r\n" ends a line, a UTF-8 byte order mark is skipped.
class LineReader {
 public:
  explicit LineReader(std::string_view data, std::size_t first_line_number = 1);
  /// The next line without its end; false at the end of the data.
  bool next(std::string_view& line);
  /// Number of the line last returned by next() (1-based).
  std::size_t line_number() const { return line_number_; }
  /// False when the line last returned is the file's last one and has no line end.
  bool terminated() const { return pos_ <= data_.size(); }
  /// True when every line after the one last returned is blank (whitespace only).
  bool rest_is_blank() const;

 private:
  std::string_view data_;
  std::size_t pos_ = 0;
  std::size_t line_number_;
};

/// Fields of one line, separated by runs of any of `separators`.
class Fields {
 public:
  Fields(std::string_view line, std::string_view separators) : line_(line), seps_(separators) {}
  bool next(std::string_view& field);
  /// How many fields the whole line holds (wherever next() is).
  std::size_t count() const;

 private:
  std::string_view line_;
  std::string_view seps_;
  std::size_t pos_ = 0;
};

inline constexpr std::string_view kWhitespace = " \t\v\f";

/// `line` without leading and trailing whitespace.
std::string_view trim(std::string_view line);

}  // namespace crust::io
