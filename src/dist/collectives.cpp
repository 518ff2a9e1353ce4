// The collective operations over MPI (the dist layer's .cpp files are the only ones that include mpi.h).
#include "crust/dist/collectives.hpp"

#include <algorithm>
#include <atomic>
#include <exception>

#include "crust/dist/ranks.hpp"
#include "crust/util/error.hpp"

#if CRUST_HAVE_MPI
#include <mpi.h>

#include "dist/patient_wait.hpp"
#endif

namespace crust::dist {
namespace {

std::atomic<std::uint64_t> g_sent{0};
bool g_shared = false, g_released = false, g_out_of_step = false;

bool joined() { return ranks().size > 1; }

}  // namespace

#if CRUST_HAVE_MPI

namespace {

/// MPI counts are ints: big messages go in pieces of at most 1 GiB.
constexpr std::size_t kPiece = std::size_t{1} << 30;

void send_bytes(const char* data, std::size_t size, int to, int tag) {
  g_sent += size;
  for (std::size_t at = 0; at < size; at += kPiece)
    MPI_Send(data + at, static_cast<int>(std::min(kPiece, size - at)), MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

void receive_bytes(char* data, std::size_t size, int from, int tag) {
  for (std::size_t at = 0; at < size; at += kPiece)
    MPI_Recv(data + at, static_cast<int>(std::min(kPiece, size - at)), MPI_BYTE, from, tag, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
}

/// Rank 0's bytes on every rank, once every rank knows their `size`.
void broadcast_payload(std::string& bytes, std::uint64_t size) {
  bytes.resize(size);
  if (ranks().rank == 0) g_sent += size * static_cast<std::uint64_t>(ranks().size - 1);
  for (std::size_t at = 0; at < size; at += kPiece)
    MPI_Bcast(bytes.data() + at, static_cast<int>(std::min(kPiece, size - at)), MPI_BYTE, 0, MPI_COMM_WORLD);
}

}  // namespace

void broadcast(std::string& bytes) {
  if (!joined()) return;
  std::uint64_t size = bytes.size();
  MPI_Bcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  broadcast_payload(bytes, size);
}

/// broadcast() for a call the other ranks may wait in for long: the size by a non-blocking
/// broadcast that they wait for patiently (patient_wait.hpp).
void broadcast_patiently(std::string& bytes) {
  if (!joined()) return;
  std::uint64_t size = bytes.size();
  MPI_Request request;
  MPI_Ibcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD, &request);
  wait_patiently(request);
  broadcast_payload(bytes, size);
}

std::vector<std::string> all_gather(const std::string& mine) {
  if (!joined()) return {mine};
  std::vector<std::string> outgoing(static_cast<std::size_t>(ranks().size), mine);
  return exchange(std::move(outgoing));
}

void sum_over_ranks(std::span<std::uint64_t> values) {
  if (joined()) MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
}
void min_over_ranks(std::span<double> values) {
  if (joined()) MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
}
void max_over_ranks(std::span<double> values) {
  if (joined()) MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
}
std::uint64_t max_over_ranks(std::uint64_t value) {
  if (joined()) MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_UINT64_T, MPI_MAX, MPI_COMM_WORLD);
  return value;
}

std::uint64_t sum_before(std::uint64_t value) {
  if (!joined()) return 0;
  std::uint64_t before = 0;
  MPI_Exscan(&value, &before, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  return ranks().rank == 0 ? 0 : before;
}

std::vector<std::string> exchange(std::vector<std::string> outgoing) {
  if (!joined()) return outgoing;
  const int k = ranks().size, me = ranks().rank;
  std::vector<std::uint64_t> out_size(static_cast<std::size_t>(k)), in_size(static_cast<std::size_t>(k));
  for (int r = 0; r < k; ++r) out_size[static_cast<std::size_t>(r)] = outgoing[static_cast<std::size_t>(r)].size();
  MPI_Alltoall(out_size.data(), 1, MPI_UINT64_T, in_size.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD);
  std::vector<std::string> incoming(static_cast<std::size_t>(k));
  incoming[static_cast<std::size_t>(me)] = std::move(outgoing[static_cast<std::size_t>(me)]);
  // Pairwise, in rounds: in round d this rank sends to me + d and receives from me - d, each
  // message in pieces of at most kPiece (both sides know its size, so the pieces match).
  for (int d = 1; d < k; ++d) {
    const int to = (me + d) % k, from = (me - d + k) % k;
    std::string& in = incoming[static_cast<std::size_t>(from)];
    in.resize(in_size[static_cast<std::size_t>(from)]);
    const std::string& out = outgoing[static_cast<std::size_t>(to)];
    g_sent += out.size();
    std::vector<MPI_Request> requests;
    for (std::size_t at = 0; at < in.size(); at += kPiece) {
      requests.emplace_back();
      MPI_Irecv(in.data() + at, static_cast<int>(std::min(kPiece, in.size() - at)), MPI_BYTE, from, 7, MPI_COMM_WORLD,
                &requests.back());
    }
    for (std::size_t at = 0; at < out.size(); at += kPiece) {
      requests.emplace_back();
      MPI_Isend(out.data() + at, static_cast<int>(std::min(kPiece, out.size() - at)), MPI_BYTE, to, 7, MPI_COMM_WORLD,
                &requests.back());
    }
    MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
    outgoing[static_cast<std::size_t>(to)] = {};
  }
  return incoming;
}

void stream_to_root(const std::string& mine, const std::function<void(int, std::string_view)>& consume) {
  if (!joined()) return consume(0, mine);
  if (ranks().rank != 0) {
    const std::uint64_t size = mine.size();
    MPI_Send(&size, 1, MPI_UINT64_T, 0, 8, MPI_COMM_WORLD);
    send_bytes(mine.data(), mine.size(), 0, 9);
    return;
  }
  consume(0, mine);
  std::string theirs;
  for (int r = 1; r < ranks().size; ++r) {
    std::uint64_t size = 0;
    MPI_Recv(&size, 1, MPI_UINT64_T, r, 8, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    theirs.resize(size);
    receive_bytes(theirs.data(), theirs.size(), r, 9);
    consume(r, theirs);
  }
  theirs = {};
}

void send_to(int to, const std::string& bytes) {
  if (!joined()) return;
  const std::uint64_t size = bytes.size();
  MPI_Send(&size, 1, MPI_UINT64_T, to, 10, MPI_COMM_WORLD);
  send_bytes(bytes.data(), bytes.size(), to, 11);
}

std::string receive_from_root() {
  if (!joined()) return {};
  std::uint64_t size = 0;
  MPI_Request request;
  MPI_Irecv(&size, 1, MPI_UINT64_T, 0, 10, MPI_COMM_WORLD, &request);
  wait_patiently(request);
  std::string bytes(size, '\0');
  receive_bytes(bytes.data(), bytes.size(), 0, 11);
  return bytes;
}

#else

void send_to(int, const std::string&) {}
std::string receive_from_root() { return {}; }
void broadcast(std::string&) {}
void broadcast_patiently(std::string&) {}
std::vector<std::string> all_gather(const std::string& mine) { return {mine}; }
void sum_over_ranks(std::span<std::uint64_t>) {}
void min_over_ranks(std::span<double>) {}
void max_over_ranks(std::span<double>) {}
std::uint64_t max_over_ranks(std::uint64_t value) { return value; }
std::uint64_t sum_before(std::uint64_t) { return 0; }
std::vector<std::string> exchange(std::vector<std::string> outgoing) { return outgoing; }
void stream_to_root(const std::string& mine, const std::function<void(int, std::string_view)>& consume) {
  consume(0, mine);
}

#endif

std::uint64_t bytes_sent() { return g_sent; }

void set_shared_job(bool shared) {
  g_shared = shared;
  g_released = false;  // a new shared input: the others wait for its steps
}
bool shared_job() { return g_shared && joined(); }

void announce_work(const std::string& what) {
  if (!shared_job() || ranks().rank != 0 || g_released) return;
  std::string copy = what;
  broadcast_patiently(copy);
  g_released = what.empty();
}

std::string await_work() {
  std::string what;
  broadcast_patiently(what);
  return what;
}

void release_waiting_ranks() {
  if (!shared_job() || ranks().rank != 0 || g_out_of_step || g_released) return;
  std::string none;
  broadcast_patiently(none);
  g_released = true;  // nothing is announced after this
}

void pieces_to_root(std::uint64_t bytes,
                    const std::function<std::string(std::uint64_t offset, std::uint64_t size)>& piece,
                    const std::function<void(int rank, std::uint64_t offset, std::string_view bytes)>& consume) {
  const std::uint64_t pieces = max_over_ranks((bytes + kPieceBytes - 1) / kPieceBytes);
  for (std::uint64_t k = 0; k < pieces; ++k) {
    const std::uint64_t at = k * kPieceBytes;
    const std::string mine = at < bytes ? piece(at, std::min(kPieceBytes, bytes - at)) : std::string();
    stream_to_root(mine, [&](int rank, std::string_view b) {
      if (!b.empty()) consume(rank, at, b);
    });
  }
}

bool agree_on_errors(const std::function<void()>& step) {
  std::string mine;  // empty, or the error's kind as one character and its message
  try {
    step();
  } catch (const Error& e) {
    mine = std::string(1, static_cast<char>('a' + static_cast<int>(e.kind()))) + e.what();
  }
  for (const std::string& failure : all_gather(mine)) {
    if (failure.empty()) continue;
    if (ranks().rank != 0) return false;
    throw Error(static_cast<Error::Kind>(failure[0] - 'a'), failure.substr(1));
  }
  return true;
}

CollectivePhase::CollectivePhase() : exceptions_(std::uncaught_exceptions()) {}
CollectivePhase::~CollectivePhase() {
  if (std::uncaught_exceptions() > exceptions_ && joined()) g_out_of_step = true;
}
bool out_of_step() { return g_out_of_step; }

}  // namespace crust::dist
