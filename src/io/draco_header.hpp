// Internal: the check of a Draco file's header before libdraco decodes it (draco_header.cpp).
#pragma once

#include <string>
#include <string_view>

namespace crust::io {

/// Throws crust::Error (input) naming `file` when the header of the Draco data claims more
/// points or triangles than a file of its size can hold (libdraco allocates for the claimed
/// counts first: found by fuzzing, tests/fuzz/corpus/draco: a 1 KB point cloud claiming 67M
/// points took 1.5 GB, a mesh claiming 50M triangles 600 MB), for bitstreams before 2.0
/// (Draco before 1.3, 2018), whose fields differ, and for kd-tree point clouds before 2.3
/// (libdraco's legacy kd-tree decoder sizes an attribute from its data: 160 bytes asked for
/// 8 GB). Data that is no Draco file passes: the
/// decoder says what is wrong.
void check_draco_claimed_sizes(const std::string& file, std::string_view data);

}  // namespace crust::io
