// Internal to the dist layer (with MPI): waiting for a non-blocking MPI call without Open
// MPI's full-speed polling, for the calls a rank may wait in for long (rank 0's whole run):
// a waiting rank would otherwise take a core from rank 0 on a shared node.
#pragma once

#include <chrono>
#include <thread>

#include <mpi.h>

namespace crust::dist {

/// Tests `request` every 5 ms until it is complete.
inline void wait_patiently(MPI_Request& request) {
  for (int done = 0;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace crust::dist
