// Internal: a whole file read into memory with one read, and extension helpers.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace crust::io {

struct FileBuffer {
  std::unique_ptr<char[]> data;
  std::size_t size = 0;
  std::string_view view() const { return {data.get(), size}; }
};

/// Reads the whole file. Throws crust::Error (input): "cannot open", "file is empty".
FileBuffer load_file(const std::filesystem::path& path);

/// The extension of `path` in lower case, with its dot (".ply"); empty when there is none.
std::string lowercase_extension(const std::filesystem::path& path);

}  // namespace crust::io
