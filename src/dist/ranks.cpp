// The ranks of an MPI job: the only translation unit that includes mpi.h.
#include "crust/dist/ranks.hpp"

#include <cstdio>
#include <cstdlib>
#include <limits>
#include <unistd.h>

#if CRUST_HAVE_MPI
#include <mpi.h>

#include "dist/patient_wait.hpp"
#endif

namespace crust::dist {
namespace {

Ranks g_ranks;

}  // namespace

#if CRUST_HAVE_MPI

namespace {

bool g_joined = false;

/// Whether a launcher started this process: it then waits for MPI_Init.
bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(name)) return true;
  return false;
}

}  // namespace

Ranks start(int* argc, char*** argv) {
  if (g_joined || !launched_by_mpi()) return g_ranks;
  int provided = 0;
  // Only the main thread calls MPI (TBB's workers never do).
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_ranks.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_ranks.size);
  g_joined = true;
  return g_ranks;
}

void stop() {
  if (!g_joined) return;
  // MPI_Finalize waits for the other ranks polling at full speed: a rank done early (the
  // decimation over the ranks is over) would take a core from rank 0 through the rest of
  // its run. A non-blocking barrier, tested every few milliseconds, waits for all first.
  if (g_ranks.size > 1) {
    MPI_Request request;
    MPI_Ibarrier(MPI_COMM_WORLD, &request);
    wait_patiently(request);
  }
  MPI_Finalize();
  g_joined = false;
}

std::vector<std::string> gather_to_root(const std::string& mine) {
  if (!g_joined) return {mine};
  const int length = static_cast<int>(mine.size());
  std::vector<int> lengths(g_ranks.rank == 0 ? g_ranks.size : 0);
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<int> offsets(lengths.size());
  std::int64_t total = 0;
  for (std::size_t r = 0; r < lengths.size(); ++r) offsets[r] = static_cast<int>(total), total += lengths[r];
  if (total > std::numeric_limits<int>::max()) {  // MPI counts are ints: beyond 2 GiB the offsets would wrap
    std::fprintf(stderr, "crust: rank 0 cannot gather %lld bytes from the ranks in one call\n", static_cast<long long>(total));
    abort_job(1);
  }
  std::string all(static_cast<std::size_t>(total), '\0');
  MPI_Gatherv(mine.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  std::vector<std::string> parts;
  for (std::size_t r = 0; r < lengths.size(); ++r)
    parts.push_back(all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(lengths[r])));
  return parts;
}

std::int64_t sum_over_ranks(std::int64_t mine) {
  if (!g_joined) return mine;
  std::int64_t total = 0;
  MPI_Allreduce(&mine, &total, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  return total;
}

void abort_job(int status) {
  if (g_joined) MPI_Abort(MPI_COMM_WORLD, status);
  std::_Exit(status);
}

#else

Ranks start(int*, char***) { return g_ranks; }
void stop() {}
std::vector<std::string> gather_to_root(const std::string& mine) { return {mine}; }
std::int64_t sum_over_ranks(std::int64_t mine) { return mine; }
void abort_job(int status) { std::_Exit(status); }

#endif

Ranks ranks() { return g_ranks; }

std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "unknown";
  return name;
}

}  // namespace crust::dist
