// Internal: the records of a staged mesh file (staged_mesh.hpp) through its mapping, checked
// against the counts the mesh says it holds.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>

#include "crust/util/error.hpp"
#include "io/mapped_file.hpp"

namespace crust::io {

/// The first `count` records of `map` (the file at `path`). Throws crust::Error (input)
/// naming the file when it is shorter.
template <class T>
std::span<const T> staged_records(const MappedFile& map, std::uint64_t count, const std::filesystem::path& path) {
  if (map.size() < count * sizeof(T)) throw input_error(path.string(), "the staged mesh file is truncated");
  return {static_cast<const T*>(map.data()), static_cast<std::size_t>(count)};
}

}  // namespace crust::io
