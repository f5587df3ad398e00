#pragma once
// Forward halo exchange: owners send the kinematic state of their gridpoints to every rank holding a
// ghost copy, with persistent non-blocking messages (MPI_Send_init / MPI_Recv_init, MPI_Startall).
#include <cstddef>
#include <memory>
#include <vector>

#include "archdem/model.hpp"

namespace archdem {

class MpiCommunicator;

class HaloExchange {
 public:
  HaloExchange();
  ~HaloExchange();
  HaloExchange(const HaloExchange&) = delete;
  HaloExchange& operator=(const HaloExchange&) = delete;

  // Collective. `gid` are the global ids of the local gridpoints (sorted ascending), `owner` their owner
  // ranks; every local gridpoint not owned by this rank is a ghost, refreshed by forward().
  void build(MpiCommunicator& comm, const std::vector<GlobalId>& gid, const std::vector<int>& owner);
  // Collective: x, y, ux, uy, vx, vy of every ghost from its owner.
  void forward(Model& m);

  std::size_t ghosts() const;
  std::size_t neighbours() const;
  static constexpr int kFields = 6;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace archdem
