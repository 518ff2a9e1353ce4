// The collective operations of one job spread over the ranks (distributed_decimation.cpp):
// every rank calls each of them in the same order. With one rank each is local (a copy or
// nothing), so the callers need no second path.
#pragma once

#include <cstdint>
#include <cstring>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "crust/dist/ranks.hpp"

namespace crust::dist {

/// Rank 0's `bytes` on every rank (resized on the others).
void broadcast(std::string& bytes);

/// Every rank's `mine`, in rank order, on every rank.
std::vector<std::string> all_gather(const std::string& mine);

/// broadcast() and gather_to_root() of a plain struct: rank 0's `value` on every rank; every
/// rank's `mine` on rank 0 in rank order (nothing on the others).
template <class T>
void broadcast_value(T& value) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::string bytes(reinterpret_cast<const char*>(&value), sizeof value);
  broadcast(bytes);
  std::memcpy(&value, bytes.data(), sizeof value);
}
template <class T>
std::vector<T> gather_values_to_root(const T& mine) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::vector<T> all;
  for (const std::string& part : gather_to_root(std::string(reinterpret_cast<const char*>(&mine), sizeof mine))) {
    all.emplace_back();
    std::memcpy(&all.back(), part.data(), sizeof(T));
  }
  return all;
}

/// A vector's elements as the bytes of a message, and a message's elements (a whole number
/// of them) appended to a vector; the elements are plain structs.
template <class T>
std::string bytes_of(const std::vector<T>& items) {
  static_assert(std::is_trivially_copyable_v<T>);
  return {reinterpret_cast<const char*>(items.data()), items.size() * sizeof(T)};
}
template <class T>
void append_items(std::string_view bytes, std::vector<T>& items) {
  static_assert(std::is_trivially_copyable_v<T>);
  const std::size_t at = items.size(), n = bytes.size() / sizeof(T);
  if (n == 0) return;  // memcpy wants real pointers even for no bytes
  items.resize(at + n);
  std::memcpy(items.data() + at, bytes.data(), n * sizeof(T));
}
/// Rank 0's `items` on every rank (resized on the others).
template <class T>
void broadcast_items(std::vector<T>& items) {
  std::string bytes = ranks().rank == 0 ? bytes_of(items) : std::string();
  broadcast(bytes);
  if (ranks().rank == 0) return;
  items.clear();
  append_items(bytes, items);
}

/// Element-wise over the ranks, in place, on every rank.
void sum_over_ranks(std::span<std::uint64_t> values);
void min_over_ranks(std::span<double> values);
void max_over_ranks(std::span<double> values);
std::uint64_t max_over_ranks(std::uint64_t value);

/// The sum of `value` over the ranks before this one (0 on rank 0).
std::uint64_t sum_before(std::uint64_t value);

/// All-to-all: `outgoing[r]` goes to rank r (outgoing has one entry per rank); returns what
/// every rank sent this one, in rank order (this rank's own entry included).
std::vector<std::string> exchange(std::vector<std::string> outgoing);

/// Hands every rank's `mine` to `consume(rank, bytes)` on rank 0, one rank after another in
/// rank order (rank 0 holds its own and one other rank's bytes at a time).
void stream_to_root(const std::string& mine, const std::function<void(int rank, std::string_view bytes)>& consume);

/// Every rank's `bytes` bytes, read as `piece(offset, size)`, handed to rank 0's
/// `consume(rank, offset, bytes)` in pieces of at most kPieceBytes (64 MiB): round by round,
/// each round every rank's next piece in rank order (rank 0 holds one piece per rank at a
/// time). Rank 0's own pieces are consumed too.
inline constexpr std::uint64_t kPieceBytes = std::uint64_t{64} << 20;
void pieces_to_root(std::uint64_t bytes,
                    const std::function<std::string(std::uint64_t offset, std::uint64_t size)>& piece,
                    const std::function<void(int rank, std::uint64_t offset, std::string_view bytes)>& consume);

/// Runs `step` on every rank, then agrees on how it went: when it threw crust::Error on any
/// rank, the error of the lowest such rank (its kind and message) is thrown on rank 0 and
/// the other ranks return false, so that none is left in a collective call and rank 0
/// reports the error as one process would. True when every rank succeeded. Collective.
bool agree_on_errors(const std::function<void()>& step);

/// Rank 0's `bytes` to rank `to` (blocking until it can reuse them), and what another rank
/// receives of it: receive_from_root() waits patiently (a rank may wait in it while rank 0
/// works), as await_work does.
void send_to(int to, const std::string& bytes);
std::string receive_from_root();

/// The bytes this rank has sent to other ranks so far (the per-rank figures).
std::uint64_t bytes_sent();

/// One input over all ranks (`crust reconstruct` under mpirun): rank 0 runs the pipeline and
/// calls the other ranks in for the steps they share. The other ranks wait in
/// await_work() for rank 0's announce_work(what) and get `what`; release_waiting_ranks()
/// tells them there is no (more) work (an empty `what`): rank 0 calls it when its run ends,
/// however it ends, before any announcement or after the shared steps (rank 0 may announce
/// several: the decimation, the tiles). set_shared_job(true) starts a shared input (`crust
/// run` shares one input after another the same way).
void set_shared_job(bool shared);
bool shared_job();
void announce_work(const std::string& what);
std::string await_work();
void release_waiting_ranks();

/// While a phase of collective calls runs on every rank: a rank that leaves it by an
/// exception leaves the others waiting in a collective call, so the job can only be stopped
/// as a whole (abort_job). out_of_step() says whether that happened.
class CollectivePhase {
 public:
  CollectivePhase();
  ~CollectivePhase();
  CollectivePhase(const CollectivePhase&) = delete;
  CollectivePhase& operator=(const CollectivePhase&) = delete;

 private:
  int exceptions_;
};
bool out_of_step();

}  // namespace crust::dist
