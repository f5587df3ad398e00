// C API only: keep Open MPI's C++ bindings (and their link dependency) out.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include "parallel/halo_exchange.hpp"

#include <mpi.h>

#include <algorithm>
#include <stdexcept>

#include "parallel/mpi_communicator.hpp"

namespace archdem {

struct HaloExchange::Impl {
  struct Link {
    int rank;
    std::vector<Index> local;    // gridpoints packed (send) or unpacked (receive), in gid order
    std::vector<double> buffer;  // kFields values per gridpoint; fixed address for the persistent request
  };
  std::vector<Link> sends, recvs;
  std::vector<MPI_Request> requests;  // receives first, then sends
  std::size_t ghosts = 0;

  void free_requests() {
    for (MPI_Request& r : requests)
      if (r != MPI_REQUEST_NULL) MPI_Request_free(&r);
    requests.clear();
  }
};

HaloExchange::HaloExchange() : impl_(std::make_unique<Impl>()) {}
HaloExchange::~HaloExchange() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) impl_->free_requests();
}

std::size_t HaloExchange::ghosts() const { return impl_->ghosts; }
std::size_t HaloExchange::neighbours() const {
  std::vector<int> r;
  for (const auto& l : impl_->sends) r.push_back(l.rank);
  for (const auto& l : impl_->recvs) r.push_back(l.rank);
  std::sort(r.begin(), r.end());
  return static_cast<std::size_t>(std::unique(r.begin(), r.end()) - r.begin());
}

void HaloExchange::build(MpiCommunicator& comm, const std::vector<GlobalId>& gid, const std::vector<int>& owner) {
  Impl& im = *impl_;
  im.free_requests();
  im.sends.clear();
  im.recvs.clear();
  im.ghosts = 0;
  const int me = comm.rank(), np = comm.size();
  std::vector<std::vector<std::int64_t>> want(np);
  std::vector<std::vector<Index>> recv_local(np);
  for (std::size_t i = 0; i < gid.size(); ++i) {
    if (owner[i] == me) continue;
    if (owner[i] < 0 || owner[i] >= np) throw std::logic_error("halo: gridpoint without a valid owner");
    want[owner[i]].push_back(gid[i]);
    recv_local[owner[i]].push_back(static_cast<Index>(i));
    ++im.ghosts;
  }
  const auto asked = comm.alltoallv(want);  // asked[q]: gids rank q holds as ghosts and I own
  for (int q = 0; q < np; ++q) {
    if (!asked[q].empty()) {
      Impl::Link l{q, {}, {}};
      for (std::int64_t g : asked[q]) {
        const auto it = std::lower_bound(gid.begin(), gid.end(), g);
        if (it == gid.end() || *it != g || owner[it - gid.begin()] != me)
          throw std::logic_error("halo: rank " + std::to_string(q) + " asked for gridpoint " + std::to_string(g) +
                                 " which rank " + std::to_string(me) + " does not own");
        l.local.push_back(static_cast<Index>(it - gid.begin()));
      }
      l.buffer.resize(l.local.size() * kFields);
      im.sends.push_back(std::move(l));
    }
    if (!recv_local[q].empty()) {
      Impl::Link l{q, std::move(recv_local[q]), {}};
      l.buffer.resize(l.local.size() * kFields);
      im.recvs.push_back(std::move(l));
    }
  }
  constexpr int kTag = 4242;
  for (auto& l : im.recvs) {
    MPI_Request r;
    MPI_Recv_init(l.buffer.data(), static_cast<int>(l.buffer.size()), MPI_DOUBLE, l.rank, kTag, MPI_COMM_WORLD, &r);
    im.requests.push_back(r);
  }
  for (auto& l : im.sends) {
    MPI_Request r;
    MPI_Send_init(l.buffer.data(), static_cast<int>(l.buffer.size()), MPI_DOUBLE, l.rank, kTag, MPI_COMM_WORLD, &r);
    im.requests.push_back(r);
  }
}

void HaloExchange::forward(Model& m) {
  Impl& im = *impl_;
  if (im.requests.empty()) return;
  Gridpoints& p = m.gp;
  for (auto& l : im.sends) {
    double* b = l.buffer.data();
    for (Index i : l.local) {
      b[0] = p.x[i]; b[1] = p.y[i]; b[2] = p.ux[i]; b[3] = p.uy[i]; b[4] = p.vx[i]; b[5] = p.vy[i];
      b += kFields;
    }
  }
  MPI_Startall(static_cast<int>(im.requests.size()), im.requests.data());
  MPI_Waitall(static_cast<int>(im.requests.size()), im.requests.data(), MPI_STATUSES_IGNORE);
  for (auto& l : im.recvs) {
    const double* b = l.buffer.data();
    for (Index i : l.local) {
      p.x[i] = b[0]; p.y[i] = b[1]; p.ux[i] = b[2]; p.uy[i] = b[3]; p.vx[i] = b[4]; p.vy[i] = b[5];
      b += kFields;
    }
  }
}

}  // namespace archdem
