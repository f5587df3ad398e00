#pragma once
// The field groups of results.h5: at the end of every stage, every field_interval steps, and at the
// case's field loads; and results.xdmf listing them (collective writes, every rank alike).
#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace archdem {

class ResultsWriter;
class Solver;
struct CaseSpec;
struct RunEngine;
struct StageSpec;

class FieldOutput {
 public:
  FieldOutput(ResultsWriter& w, RunEngine& e, const CaseSpec& global);
  // At every ratio check (Solver::progress).
  void at_check(const StageSpec& st, const Solver& s);
  // The fields at the end of stage `k`, "/fields/<k>_<name>".
  void write_stage_end(std::size_t k, const StageSpec& st);
  // results.xdmf in `outdir` over the groups written (rank 0 alone).
  void write_xdmf(const std::string& outdir) const;

 private:
  void write_group(const std::string& group, const Solver& s);
  void write_crossed_loads(const Solver& s);

  ResultsWriter& w_;
  RunEngine& e_;
  std::int64_t every_;  // field_interval of the case, 0 = none
  std::int64_t next_field_;
  std::vector<double> field_loads_;  // N, increasing
  double peak_before_;               // the running peak at the previous check (or as restored)
  std::set<std::string> load_groups_;
  std::vector<std::string> groups_;
  std::vector<double> times_;
};

}  // namespace archdem
