#include "io/file_buffer.hpp"

#include <cctype>
#include <cerrno>
#include <cstring>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "crust/util/error.hpp"

namespace crust::io {

FileBuffer load_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw input_error(file, "cannot open: is a directory");
  struct stat st {};
  if (::stat(file.c_str(), &st) == 0 && !S_ISREG(st.st_mode))  // open() of a FIFO would wait for a writer
    throw input_error(file, std::string("cannot read points from ") +
                                (S_ISFIFO(st.st_mode) ? "a FIFO (named pipe)"
                                 : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                                                                              : "something that is not a regular file") +
                                ": crust reads its input more than once; save the points to a file first");
  const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);  // for errno's message
  if (fd < 0) throw input_error(file, std::string("cannot open: ") + std::strerror(errno));
  FileBuffer buffer;
  buffer.identity = file_identity(fd);
  ::close(fd);
  if (buffer.identity.size == 0) throw input_error(file, "file is empty");
  try {
    buffer.map = MappedFile(path);
  } catch (const Error& e) {
    throw input_error(file, std::string("cannot map: ") + e.what());
  }
  buffer.map.advise(MappedFile::Advice::sequential);
  return buffer;
}

FileIdentity file_identity(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return {};
  const auto ns = [](const timespec& t) { return static_cast<std::int64_t>(t.tv_sec) * 1000000000 + t.tv_nsec; };
  return {static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino),
          static_cast<std::uint64_t>(st.st_size), ns(st.st_mtim), ns(st.st_ctim)};
}

std::string identity_change(const std::filesystem::path& path, const FileIdentity& was) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return std::string("it cannot be opened any more (") + std::strerror(errno) + ")";
  const FileIdentity now = file_identity(fd);
  ::close(fd);
  if (now.device != was.device || now.inode != was.inode) return "it was replaced by another file";
  if (now.size != was.size)
    return "its size changed from " + std::to_string(was.size) + " to " + std::to_string(now.size) + " bytes";
  if (now.mtime_ns != was.mtime_ns || now.ctime_ns != was.ctime_ns) return "it was written to";
  return "";
}

std::string lowercase_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace crust::io
