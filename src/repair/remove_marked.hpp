// Drops the triangles marked in `removed` (the repair steps mark, then compact once).
#pragma once

#include <cstdint>
#include <vector>

#include "crust/util/types.hpp"

namespace crust::detail {

inline std::size_t remove_marked(std::vector<Triangle>& triangles, const std::vector<std::uint8_t>& removed) {
  std::size_t out = 0;
  for (std::size_t t = 0; t < triangles.size(); ++t)
    if (!removed[t]) triangles[out++] = triangles[t];
  const std::size_t gone = triangles.size() - out;
  triangles.resize(out);
  return gone;
}

}  // namespace crust::detail
