// Internal: a component's summary from its counts (inspect_mesh and the streamed inspection).
#pragma once

#include <cstddef>
#include <cstdint>

#include "crust/mesh/inspect.hpp"

namespace crust::detail {

/// Closed: no boundary edge; genus only when closed, orientable and manifold.
inline ComponentSummary component_summary(std::size_t triangles, std::size_t vertices, std::size_t edges, bool boundary,
                                          bool nonmanifold, bool conflict) {
  ComponentSummary s;
  s.triangles = triangles;
  s.closed = !boundary;
  s.orientable = !conflict;
  s.euler = static_cast<std::int64_t>(vertices) - static_cast<std::int64_t>(edges) + static_cast<std::int64_t>(triangles);
  if (s.closed && s.orientable && !nonmanifold) s.genus = static_cast<int>((2 - s.euler) / 2);
  return s;
}

}  // namespace crust::detail
