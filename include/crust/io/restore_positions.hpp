// The exact input coordinates of a mesh's vertices. The grid stores float32 positions
// relative to the bounding-box centre (about 3e-8 of the extent apart from the input); one
// more streaming pass over the input puts every vertex back on its input point exactly.
#pragma once

#include "crust/io/point_stream.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// Sets every vertex with a vertex_input_index (other than kNoInputIndex) to the input record
/// of that index. The mesh becomes absolute (origin 0): writers add the origin back, and
/// (p - o) + o is not always p in floating point. Returns the number of vertices set. Throws crust::Error (input) when an
/// index is not a finite record of the stream (the file changed during the run).
std::size_t restore_input_positions(Mesh& mesh, PointStream& stream);

}  // namespace crust
