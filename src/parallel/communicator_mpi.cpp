// MPI's communicator (parallel/communicator.h): MPI_COMM_WORLD and its duplicates. Message counts
// are MPI's int (docs/scaling.md, "Limits").
#include "parallel/communicator.h"

#ifdef PEBBLEDEM_HAVE_MPI

#include <mpi.h>

#include <algorithm>

namespace pebbledem::parallel {
namespace {

bool mpi_running() {
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  return initialised && !finalised;
}

MPI_Op mpi_op(Communicator::Op op) {
  switch (op) {
    case Communicator::Op::sum: return MPI_SUM;
    case Communicator::Op::max: return MPI_MAX;
    case Communicator::Op::min: return MPI_MIN;
  }
  return MPI_SUM;
}

class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator(MPI_Comm comm, bool owned) : comm_(comm), owned_(owned) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }
  ~MpiCommunicator() override {
    if (owned_ && mpi_running()) MPI_Comm_free(&comm_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::unique_ptr<Communicator> duplicate() const override {
    MPI_Comm copy = MPI_COMM_NULL;
    MPI_Comm_dup(comm_, &copy);
    return std::make_unique<MpiCommunicator>(copy, true);
  }
  void barrier() override { MPI_Barrier(comm_); }
  void all_reduce(std::span<double> values, Op op) override {
    MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, mpi_op(op), comm_);
  }
  void all_reduce(std::span<std::int64_t> values, Op op) override {
    MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_INT64_T, mpi_op(op), comm_);
  }
  void begin_max(double value) override {
    pending_ = value;
    MPI_Iallreduce(MPI_IN_PLACE, &pending_, 1, MPI_DOUBLE, MPI_MAX, comm_, &request_);
  }
  double end_max() override {
    MPI_Wait(&request_, MPI_STATUS_IGNORE);
    return pending_;
  }
  std::vector<double> all_gather(double value) override {
    std::vector<double> all(static_cast<std::size_t>(size_), value);
    MPI_Allgather(&value, 1, MPI_DOUBLE, all.data(), 1, MPI_DOUBLE, comm_);
    return all;
  }
  void broadcast(std::vector<char>& bytes, int root) override {
    long long length = static_cast<long long>(bytes.size());
    MPI_Bcast(&length, 1, MPI_LONG_LONG, root, comm_);
    bytes.resize(static_cast<std::size_t>(length));
    MPI_Bcast(bytes.data(), static_cast<int>(length), MPI_CHAR, root, comm_);
  }
  std::vector<char> gather(std::span<const char> local, int root) override {
    long long bytes = static_cast<long long>(local.size());
    std::vector<long long> all(static_cast<std::size_t>(size_));
    MPI_Gather(&bytes, 1, MPI_LONG_LONG, all.data(), 1, MPI_LONG_LONG, root, comm_);
    std::vector<int> counts(static_cast<std::size_t>(size_)), offsets(static_cast<std::size_t>(size_));
    long long total = 0;
    for (std::size_t r = 0; r < all.size(); ++r) offsets[r] = static_cast<int>(total), counts[r] = static_cast<int>(all[r]), total += all[r];
    std::vector<char> out(rank_ == root ? static_cast<std::size_t>(total) : 0);
    MPI_Gatherv(local.data(), static_cast<int>(bytes), MPI_BYTE, out.data(), counts.data(), offsets.data(), MPI_BYTE, root, comm_);
    return out;
  }
  void all_to_all(const std::vector<std::vector<double>>& send, std::vector<std::vector<double>>& recv) override {
    const auto n = static_cast<std::size_t>(size_);
    std::vector<int> send_count(n), send_offset(n), recv_count(n), recv_offset(n);
    std::vector<double> flat;
    for (std::size_t r = 0; r < n; ++r) {
      send_offset[r] = static_cast<int>(flat.size()), send_count[r] = static_cast<int>(send[r].size());
      flat.insert(flat.end(), send[r].begin(), send[r].end());
    }
    MPI_Alltoall(send_count.data(), 1, MPI_INT, recv_count.data(), 1, MPI_INT, comm_);
    int total = 0;
    for (std::size_t r = 0; r < n; ++r) recv_offset[r] = total, total += recv_count[r];
    std::vector<double> in(static_cast<std::size_t>(total));
    MPI_Alltoallv(flat.data(), send_count.data(), send_offset.data(), MPI_DOUBLE, in.data(), recv_count.data(), recv_offset.data(),
                  MPI_DOUBLE, comm_);
    recv.assign(n, {});
    for (std::size_t r = 0; r < n; ++r)
      recv[r].assign(in.begin() + recv_offset[r], in.begin() + recv_offset[r] + recv_count[r]);
  }
  void swap_with_neighbours(const int neighbour[2], const std::vector<double> out[2], std::vector<double> in[2],
                            const std::size_t* known_in) override {
    long long out_size[2] = {static_cast<long long>(out[0].size()), static_cast<long long>(out[1].size())};
    long long in_size[2] = {0, 0};
    MPI_Request request[4];
    int n = 0;
    // Tag = direction of travel: 0 towards the low neighbour, 1 towards the high one.
    if (known_in) {
      in_size[0] = static_cast<long long>(known_in[0]), in_size[1] = static_cast<long long>(known_in[1]);
    } else {
      for (int d = 0; d < 2; ++d) {
        if (neighbour[d] < 0) continue;
        MPI_Irecv(&in_size[d], 1, MPI_LONG_LONG, neighbour[d], 1 - d, comm_, &request[n++]);
        MPI_Isend(&out_size[d], 1, MPI_LONG_LONG, neighbour[d], d, comm_, &request[n++]);
      }
      MPI_Waitall(n, request, MPI_STATUSES_IGNORE);
    }
    n = 0;
    for (int d = 0; d < 2; ++d) {
      in[d].resize(neighbour[d] < 0 ? 0 : static_cast<std::size_t>(in_size[d]));
      if (neighbour[d] < 0) continue;
      MPI_Irecv(in[d].data(), static_cast<int>(in_size[d]), MPI_DOUBLE, neighbour[d], 3 - d, comm_, &request[n++]);
      MPI_Isend(out[d].data(), static_cast<int>(out_size[d]), MPI_DOUBLE, neighbour[d], 2 + d, comm_, &request[n++]);
    }
    MPI_Waitall(n, request, MPI_STATUSES_IGNORE);
  }

 private:
  MPI_Comm comm_;
  bool owned_;
  int rank_ = 0, size_ = 1;
  double pending_ = 0;
  MPI_Request request_ = MPI_REQUEST_NULL;
};

}  // namespace

Communicator* mpi_world() {
  if (!mpi_running()) return nullptr;
  static MpiCommunicator world(MPI_COMM_WORLD, false);
  return &world;
}

}  // namespace pebbledem::parallel

#else

namespace pebbledem::parallel {
Communicator* mpi_world() { return nullptr; }
}  // namespace pebbledem::parallel

#endif
