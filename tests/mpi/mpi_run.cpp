// MPI test driver: runs the stacked-blocks model on any number of ranks, checks partition coverage and
// the collective HDF5 round trip, reports contacts formed across ranks, and writes results.h5 so that
// runs on different rank counts can be compared bitwise with h5diff.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "archdem/solver.hpp"
#include "io/results_writer.hpp"
#include "parallel/decomposition.hpp"
#include "mpi_check.hpp"
#include "parallel/mpi_communicator.hpp"
#include "parallel/parallel_file_access.hpp"
#include "parallel/run_output.hpp"
#include "test_model.hpp"

using namespace archdem;

namespace {
using archdem::testing::check;
}  // namespace

int main(int argc, char** argv) {
  MpiSession session(&argc, &argv);
  MpiCommunicator comm;
  std::string out = "mpi_run.h5", partition = "metis";
  bool expect_cross = false, expect_rebuild = false, serial = false;
  std::int64_t settle = 2500, load = 400;
  double hold_margin = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--partition" && i + 1 < argc) partition = argv[++i];
    else if (a == "--expect-cross-contact") expect_cross = true;
    else if (a == "--expect-rebuild") expect_rebuild = true;
    else if (a == "--serial") serial = true;
    else if (a == "--hold-margin" && i + 1 < argc) hold_margin = std::atof(argv[++i]);
    else if (a == "--settle" && i + 1 < argc) settle = std::atoll(argv[++i]);
    else if (a == "--load" && i + 1 < argc) load = std::atoll(argv[++i]);
    else out = a;
  }
  try {
    const CaseSpec global = testing::stacked_blocks_case(settle, load);
    if (serial) {
      // The plain serial solver (no hooks, no decomposition): its histories must equal the MPI runs'.
      CaseSpec c = global;
      SerialCommunicator sc;
      Solver s(c, sc);
      for (const StageSpec& st : c.stages) s.run_stage(st);
      const MpiFileAccess all_ranks;
      ResultsWriter w(out, comm, all_ranks.id());
      w.write_histories(s.histories());
      return 0;
    }
    DecompositionOptions opt;
    if (hold_margin >= 0) opt.hold_margin = hold_margin;
    if (partition == "blocks") {
      // Block b on rank b % np: the dropped block (5) and the block it lands on (4) differ for np >= 2.
      for (std::size_t e = 0; e < global.model.zones.size(); ++e)
        opt.zone_part.push_back(global.model.zones.block[e] % comm.size());
    }
    Decomposition d(global, comm, &std::cout, opt);
    const Model& lm = d.local().model;

    // Coverage: every gridpoint owned exactly once, every zone reported exactly once, and every zone
    // touching an owned gridpoint present locally.
    {
      std::vector<std::int64_t> gp_count(global.model.gp.size(), 0), zone_count(global.model.zones.size(), 0);
      for (Index i : d.reported_gridpoints()) ++gp_count[lm.gp.gid[i]];
      for (Index e : d.reported_zones()) ++zone_count[lm.zones.gid[e]];
      comm.sum(gp_count);
      comm.sum(zone_count);
      bool ok = true;
      for (auto v : gp_count) ok = ok && v == 1;
      for (auto v : zone_count) ok = ok && v == 1;
      check(comm, ok, "partition coverage: every gridpoint and zone owned exactly once");
      std::vector<int> zones_at(global.model.gp.size(), 0), local_at(lm.gp.size(), 0);
      for (const auto& z : global.model.zones.gp)
        for (Index g : z) ++zones_at[g];
      for (const auto& z : lm.zones.gp)
        for (Index g : z) ++local_at[g];
      bool complete = true;
      for (Index i : d.reported_gridpoints()) complete = complete && local_at[i] == zones_at[lm.gp.gid[i]];
      check(comm, complete, "every zone of an owned gridpoint is held");
    }

    Solver s(d.local(), comm, d.hooks());
    const MpiFileAccess all_ranks;
    ResultsWriter w(out, comm, all_ranks.id());
    int k = 0;
    for (const StageSpec& st : global.stages) {
      const StageResult r = s.run_stage(st);
      if (comm.rank() == 0)
        std::cout << "stage " << r.name << ": " << r.steps << " steps, ratio " << r.final_ratio << ", remaps "
                  << s.remaps() << ", rebuilds " << d.rebuilds() << "\n";
      write_fields(w, d, comm, "/fields/" + std::to_string(k++) + "_" + st.name, s);
    }
    w.write_histories(s.histories());

    // Contacts between the multi-zone block (4) and the dropped block (5), formed during the run.
    std::int64_t n[2] = {0, 0};
    const Model& m = d.local().model;
    const auto& owner = d.partition().gp_owner;
    for (Index i : d.reported_contacts()) {
      const GlobalId a = m.blocks.gid[m.contacts.block_a[i]], b = m.blocks.gid[m.contacts.block_b[i]];
      if (!((a == 4 && b == 5) || (a == 5 && b == 4))) continue;
      ++n[0];
      const int oc = owner[m.gp.gid[m.contacts.corner[i]]];
      if (oc != owner[m.gp.gid[m.contacts.e0[i]]] || oc != owner[m.gp.gid[m.contacts.e1[i]]]) ++n[1];
    }
    comm.sum(n);
    if (comm.rank() == 0) std::cout << "dropped-block contacts " << n[0] << ", across ranks " << n[1] << "\n";
    check(comm, n[0] > 0, "the dropped block formed contacts");
    if (expect_cross) check(comm, n[1] > 0, "contacts formed between blocks on different ranks");
    if (expect_rebuild) check(comm, d.rebuilds() > 0, "the local models were rebuilt when a block came near");

    // Collective HDF5 round trip: read back owned values and (another selection) ghost values.
    {
      const std::string f = "/fields/" + std::to_string(k - 1) + "_" + global.stages.back().name + "/gridpoints/";
      std::vector<GlobalId> own, ghost;
      std::vector<double> own_v, ghost_v;
      for (std::size_t i = 0; i < m.gp.size(); ++i) {
        (d.owns_gridpoint(static_cast<Index>(i)) ? own : ghost).push_back(m.gp.gid[i]);
        (d.owns_gridpoint(static_cast<Index>(i)) ? own_v : ghost_v).push_back(m.gp.uy[i]);
      }
      w.flush();
      const auto r1 = w.read_field(f + "uy", own);
      const auto r2 = w.read_field(f + "uy", ghost);
      bool ok = r1 == own_v && r2 == ghost_v;
      check(comm, ok, "collective HDF5 round trip of gridpoint uy (owned and ghost selections)");
    }
  } catch (const std::exception& e) {
    std::cerr << "rank " << comm.rank() << ": " << e.what() << "\n";
    return 2;
  }
  return archdem::testing::mpi_failures == 0 ? 0 : 1;
}
