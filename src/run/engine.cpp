#include "run/engine.hpp"

#include <iostream>

namespace archdem {

namespace {

// A fresh solver, or one that continues the checkpoint's state (its arrays by gid made local).
Solver make_solver(Decomposition& d, MpiCommunicator& comm, const Checkpoint* restart) {
  if (!restart) return Solver(d.local(), comm, d.hooks());
  SolverState ls = restart->solver;
  ls.gravity_mass = d.gridpoint_array_to_local(restart->solver.gravity_mass);
  ls.inertial_mass = d.gridpoint_array_to_local(restart->solver.inertial_mass);
  ls.uacc = d.block_array_to_local(restart->solver.uacc);
  return Solver(d.local(), comm, d.hooks(), ls);
}

}  // namespace

RunEngine::RunEngine(const CaseSpec& global, MpiCommunicator& comm_, const Checkpoint* restart)
    : comm(comm_),
      decomposition(global, comm_, comm_.rank() == 0 ? &std::cout : nullptr, {},
                    restart ? &restart->contacts : nullptr),
      solver(make_solver(decomposition, comm_, restart)),
      monitor(decomposition, comm_) {
  if (restart) monitor.restore(restart->monitor);
}

}  // namespace archdem
