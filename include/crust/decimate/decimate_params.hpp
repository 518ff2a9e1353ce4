// Parameters of the decimation (thesis 7.3) and of the backward replay (12.1).
#pragma once

#include <cstddef>

namespace crust {

struct DecimateParams {
  /// Decimate when the input has more points than target_points (or than the memory budget
  /// allows for the Delaunay/CRUST stages when target_points is 0).
  bool enabled = true;
  std::size_t target_points = 0;
  /// Put every original point back into the mesh after reconstructing the reduced set;
  /// false stops after the reduced reconstruction (a quick preview).
  bool replay = true;
  /// How the replay holds the full-resolution mesh: in memory (fast, in parallel), or
  /// streamed region by region to the output (bounded by grid.memory_budget); automatic: streamed
  /// when the whole mesh would not fit the budget.
  enum class Streaming { automatic, always, never };
  Streaming stream_replay = Streaming::automatic;
  /// In a job over several MPI ranks: the replay streamed in parts, one per rank at once, the
  /// parts' borders finished on rank 0 (the vertices and topology of one process's replay,
  /// triangles differing near the borders); false: rank 0 replays as one process does.
  bool replay_on_ranks = true;
  /// Iterations at most (each merges every mutually nearest pair once).
  int max_iterations = 64;
};

}  // namespace crust
