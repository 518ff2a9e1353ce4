#include "io/file_buffer.hpp"

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <system_error>

#include "crust/error.hpp"

namespace crust::io {

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

FileBuffer load_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw input_error(file, "cannot open: is a directory");
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(file.c_str(), "rb"));
  if (!f) throw input_error(file, std::string("cannot open: ") + std::strerror(errno));
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw input_error(file, "cannot open: " + ec.message());
  if (size == 0) throw input_error(file, "file is empty");

  FileBuffer buffer;
  buffer.data = std::make_unique_for_overwrite<char[]>(size);
  buffer.size = static_cast<std::size_t>(size);
  std::size_t got = 0;
  while (got < buffer.size) {
    const std::size_t n = std::fread(buffer.data.get() + got, 1, buffer.size - got, f.get());
    if (n == 0) break;
    got += n;
  }
  if (got != buffer.size) {
    throw input_error(file, "read failed after " + std::to_string(got) + " of " +
                                std::to_string(buffer.size) + " bytes");
  }
  return buffer;
}

std::string lowercase_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace crust::io
