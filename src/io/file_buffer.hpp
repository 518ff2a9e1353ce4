// Internal: an input file mapped into memory (read-only, sequential access advice), and
// extension helpers. Mapped pages belong to the page cache, not to the process's private
// memory, so a reader can walk a file larger than memory.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "io/mapped_file.hpp"

namespace crust::io {

struct FileBuffer {
  MappedFile map;
  std::string_view view() const { return {static_cast<const char*>(map.data()), map.size()}; }
};

/// Maps the whole file. Throws crust::Error (input) naming the file: "cannot open: ...",
/// "file is empty".
FileBuffer load_file(const std::filesystem::path& path);

/// The extension of `path` in lower case, with its dot (".ply"); empty when there is none.
std::string lowercase_extension(const std::filesystem::path& path);

}  // namespace crust::io
