#include "io/file_buffer.hpp"

#include <cctype>
#include <cerrno>
#include <cstring>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

#include "crust/util/error.hpp"

namespace crust::io {

FileBuffer load_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw input_error(file, "cannot open: is a directory");
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);  // for errno's message
  if (fd < 0) throw input_error(file, std::string("cannot open: ") + std::strerror(errno));
  ::close(fd);
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw input_error(file, "cannot open: " + ec.message());
  if (size == 0) throw input_error(file, "file is empty");
  FileBuffer buffer;
  try {
    buffer.map = MappedFile(path);
  } catch (const Error& e) {
    throw input_error(file, std::string("cannot map: ") + e.what());
  }
  buffer.map.advise(MappedFile::Advice::sequential);
  return buffer;
}

std::string lowercase_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace crust::io
