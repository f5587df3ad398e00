#include "run/field_output.hpp"

#include "archdem/case.hpp"
#include "io/results_writer.hpp"
#include "parallel/run_output.hpp"
#include "run/engine.hpp"

namespace archdem {

FieldOutput::FieldOutput(ResultsWriter& w, RunEngine& e, const CaseSpec& global)
    : w_(w),
      e_(e),
      every_(global.field_interval),
      next_field_(every_ > 0 ? (e.solver.steps() / every_ + 1) * every_ : -1),
      field_loads_(global.field_loads),
      peak_before_(e.solver.peak_load()) {}  // the restored peak at a restart, else 0

void FieldOutput::write_group(const std::string& group, const Solver& s) {
  groups_.push_back(group);
  times_.push_back(s.time());
  write_fields(w_, e_.decomposition, e_.comm, group, s);
}

// Fields every field_interval steps at the first ratio check past each multiple.
void FieldOutput::at_check(const StageSpec& st, const Solver& s) {
  if (next_field_ > 0 && s.steps() >= next_field_) {
    write_group("/fields/step_" + std::to_string(s.steps()), s);
    next_field_ = (s.steps() / every_ + 1) * every_;
  }
  if (st.kind == StageKind::Loading) write_crossed_loads(s);
}

// Fields at chosen loads, the first time the running peak of a loading stage reaches each. The peak
// is global, so every rank decides alike; a name already written (the same load in a later loading
// stage) is not written again.
void FieldOutput::write_crossed_loads(const Solver& s) {
  for (std::size_t i : crossed_field_loads(field_loads_, peak_before_, s.peak_load())) {
    const std::string g = field_load_group(field_loads_[i]);
    if (!load_groups_.insert(g).second) continue;
    write_group(g, s);
  }
  peak_before_ = s.peak_load();
}

void FieldOutput::write_stage_end(std::size_t k, const StageSpec& st) {
  write_group("/fields/" + std::to_string(k) + "_" + st.name, e_.solver);
}

void FieldOutput::write_xdmf(const std::string& outdir) const {
  const Decomposition& d = e_.decomposition;
  archdem::write_xdmf(outdir + "/results.xdmf", "results.h5", d.global_gridpoints(), d.global_zones(), groups_,
                      times_);
}

}  // namespace archdem
