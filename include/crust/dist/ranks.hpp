// The ranks of an MPI job (mpirun, srun): which one this process is, and the few collective
// operations the pipeline needs. Without MPI (a build without it, or a process not started by
// a launcher) there is one rank and every operation is local: the pipeline runs as ever.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace crust::dist {

struct Ranks {
  int rank = 0;  // this process, 0 .. size - 1
  int size = 1;  // processes in the job
};

/// Joins the MPI job when a launcher started this process (the environment carries its rank:
/// Open MPI's OMPI_COMM_WORLD_SIZE, PMI's PMI_SIZE as srun --mpi=pmi2 and MPICH set it,
/// PMIx's PMIX_RANK) and the build has MPI; otherwise there is one rank. Call once, first.
Ranks start(int* argc, char*** argv);

/// Leaves the MPI job (MPI_Finalize) once every rank calls it, sleeping while it waits for
/// them; nothing when start() did not join one.
void stop();

/// This process's rank and the job's size (one rank before start()).
Ranks ranks();

/// The host this rank runs on (for per-rank figures).
std::string host_name();

/// Every rank's `mine`, in rank order, on rank 0; an empty vector on the others. Collective:
/// every rank calls it.
std::vector<std::string> gather_to_root(const std::string& mine);

/// The sum over all ranks, on every rank. Collective.
std::int64_t sum_over_ranks(std::int64_t mine);

/// Stops every rank of the job at once with `status` (MPI_Abort): for a failure after which
/// the ranks can no longer meet in a collective call. Without MPI, exits this process.
[[noreturn]] void abort_job(int status);

}  // namespace crust::dist
