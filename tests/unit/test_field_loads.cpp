// Fields at chosen loads (`field_loads`): the crossing decision of archdem-mpi's progress hook,
// the group names, and one run of archdem-mpi on a small loading case (the stacked-block model of the
// MPI tests, about 3000 steps of a few dozen zones: well under a second on one rank).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "archdem/case_file.hpp"
#include "mpi/test_model.hpp"
#include "parallel/run_output.hpp"

using namespace archdem;

TEST(FieldLoads, WrittenWhenTheRunningPeakFirstCrossesEach) {
  const std::vector<double> loads = {1e5, 2e5, 3e5};
  using V = std::vector<std::size_t>;
  EXPECT_EQ(crossed_field_loads(loads, 0, 5e4), V{});          // below the first
  EXPECT_EQ(crossed_field_loads(loads, 5e4, 1e5), V{0});       // reaching it counts (peak >= load)
  EXPECT_EQ(crossed_field_loads(loads, 1e5, 1.5e5), V{});      // already passed at the previous check
  EXPECT_EQ(crossed_field_loads(loads, 1.5e5, 3.5e5), (V{1, 2}));  // two in one check: both, in order
  EXPECT_EQ(crossed_field_loads(loads, 3.5e5, 3.5e5), V{});    // the peak holds: nothing new
  // A restart passes its restored peak as the previous one: loads below it are not written again.
  EXPECT_EQ(crossed_field_loads(loads, 2.2e5, 2.4e5), V{});
  EXPECT_EQ(crossed_field_loads(loads, 2.2e5, 3e5), V{2});
  EXPECT_EQ(crossed_field_loads({}, 0, 1e9), V{});
}

TEST(FieldLoads, GroupNamesInKilonewtons) {
  EXPECT_EQ(field_load_group(1e5), "/fields/load_100kN");
  EXPECT_EQ(field_load_group(2.5e5), "/fields/load_250kN");
  EXPECT_EQ(field_load_group(12.5e3), "/fields/load_12.5kN");
}

namespace {

std::vector<double> read_doubles(hid_t f, const std::string& name) {
  std::vector<double> v;
  hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  if (d < 0) return v;
  hid_t s = H5Dget_space(d);
  v.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(s);
  H5Dclose(d);
  return v;
}

double step_of(hid_t f, const std::string& group) {
  double v = -1;
  hid_t a = H5Aopen_by_name(f, group.c_str(), "step", H5P_DEFAULT, H5P_DEFAULT);
  if (a < 0) return v;
  H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  H5Aclose(a);
  return v;
}

bool exists(hid_t f, const std::string& path) {
  // Check each link of the path: H5Lexists needs the parents to exist.
  std::string sofar;
  for (std::size_t pos = 1; pos != std::string::npos;) {
    const auto next = path.find('/', pos);
    sofar = path.substr(0, next);
    if (H5Lexists(f, sofar.c_str(), H5P_DEFAULT) <= 0) return false;
    pos = next == std::string::npos ? next : next + 1;
  }
  return true;
}

}  // namespace

TEST(FieldLoads, ArchdemMpiWritesAGroupAtEachLoadReached) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("archdem_test_" + std::to_string(getpid()) + "_field_loads");
  fs::remove_all(dir);
  fs::create_directories(dir);
  CaseSpec c = archdem::testing::stacked_blocks_case();
  // kReached: about half the peak of the 400-step loading stage (the top block pushed down at 20 mm/s
  // into the stack: the load rises, not monotonically, from about 6 kN to 42 kN full width, measured),
  // so it is crossed part-way through the stage; kAbove: far above anything this stack carries here.
  constexpr double kReached = 20e3, kAbove = 1e9;
  c.field_loads = {kReached, kAbove};
  const fs::path case_path = dir / "case.h5";
  write_case(c, case_path.string());
  const std::string run = std::string(ARCHDEM_BINARY_DIR) + "/archdem-mpi " + case_path.string() + " -o " +
                          (dir / "run").string() + " --checkpoint-every 0 --quiet > " + (dir / "run.log").string() +
                          " 2>&1";
  const int status = std::system(run.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  // 3: the settle stage runs its whole budget by design (ratio tolerance 1e-12, fixed step counts).
  ASSERT_TRUE(WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 3) << "exit " << WEXITSTATUS(status);

  hid_t f = H5Fopen((dir / "run" / "results.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const std::string reached = field_load_group(kReached), above = field_load_group(kAbove);
  EXPECT_TRUE(exists(f, reached + "/zones/state")) << reached;
  EXPECT_FALSE(exists(f, above)) << above;
  const double step = step_of(f, reached);
  const double settle_end = step_of(f, "/fields/0_settle");
  ASSERT_GT(settle_end, 0);
  EXPECT_GT(step, settle_end);  // during the loading stage, not in the gravity (settle) stage
  // The load history of the loading group at that step reaches the value, and no earlier record of
  // the stage does: the group is the first crossing. (Histories every 10 steps = every ratio check,
  // and the stage has no displacement limit, so the smoothed load is the raw load of the history.)
  const auto steps = read_doubles(f, "/histories/step");
  const auto load = read_doubles(f, "/histories/top_load_y");
  H5Fclose(f);
  ASSERT_EQ(steps.size(), load.size());
  const auto at = std::find(steps.begin(), steps.end(), step);
  ASSERT_NE(at, steps.end());
  const std::size_t k = static_cast<std::size_t>(at - steps.begin());
  EXPECT_GE(load[k], kReached);
  for (std::size_t i = 0; i < k; ++i)
    if (steps[i] > settle_end) EXPECT_LT(load[i], kReached) << "step " << steps[i];
  fs::remove_all(dir);
}
