// Fused reductions (docs/parallel.md, "Reductions per step"): the bounded one-pass ExactSum and the
// number of collectives per explicit step.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

#include "archdem/communicator.hpp"
#include "archdem/solver.hpp"
#include "archdem/synthetic.hpp"
#include "io/checkpoint.hpp"

using namespace archdem;

namespace {
// One rank, counting the collectives the solver issues.
class CountingCommunicator final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void max(std::span<double>) override { ++calls; }
  void min(std::span<double>) override { ++calls; }
  void sum(std::span<std::int64_t>) override { ++calls; }
  void barrier() override { ++calls; }
  bool any(bool flag) override { ++calls; return flag; }
  long calls = 0;
};

std::vector<double> random_terms(int n, double scale, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> t(static_cast<std::size_t>(n));
  for (double& x : t) x = scale * u(rng);
  return t;
}

double bounded_sum(const std::vector<double>& terms, double bound, bool* fitted) {
  SerialCommunicator comm;
  ExactSum s(1);
  s.scale_from_bound(std::span<const double>(&bound, 1));
  for (double t : terms) { s.observe(0, t); s.add(0, t); }
  double out = NAN;
  *fitted = s.finish_bounded(comm, std::span<double>(&out, 1));
  return out;
}

double scaled_sum(const std::vector<double>& terms) {
  SerialCommunicator comm;
  ExactSum s(1);
  for (double t : terms) s.observe(0, t);
  s.agree_scale(comm);
  for (double t : terms) s.add(0, t);
  double out = NAN;
  s.finish(comm, std::span<double>(&out, 1));
  return out;
}
}  // namespace

// A bound whose power of two, raised by the headroom, is the one agree_scale takes from the largest
// term gives the same grid, hence the identical sum; and the sum is independent of the term order
// (integer addition), which is what makes it independent of the partition.
TEST(Reductions, BoundedSumEqualsScaledSumOnTheSameGrid) {
  auto terms = random_terms(5000, 3.7, 1);
  double amax = 0;
  for (double t : terms) amax = std::max(amax, std::abs(t));
  int e;
  std::frexp(amax, &e);  // agree_scale's grid: amax < 2^e
  const double bound = std::ldexp(0.75, e - ExactSum::kBoundHeadroomBits);  // same 2^e after the headroom
  bool fitted = false;
  const double a = bounded_sum(terms, bound, &fitted);
  ASSERT_TRUE(fitted);
  EXPECT_EQ(a, scaled_sum(terms));
  std::shuffle(terms.begin(), terms.end(), std::mt19937_64(7));
  EXPECT_EQ(bounded_sum(terms, bound, &fitted), a);
}

// Terms up to 2^kBoundHeadroomBits times the bound fit; one beyond does not, and the caller is told
// (it then re-sums at a fresh scale). The result of a fitting sum is within the grid resolution of the
// double sum: 5000 terms each rounded by at most half a unit of 2^(e - 38).
TEST(Reductions, BoundedSumFitsGrowthUpToTheHeadroomOnly) {
  const auto terms = random_terms(5000, 1.0, 2);
  bool fitted = false;
  const double bound = 0.3;  // < 2^-1: terms below 2^(-1 + 2) = 2 fit
  const double s = bounded_sum(terms, bound, &fitted);
  ASSERT_TRUE(fitted);
  double plain = 0;
  for (double t : terms) plain += t;
  EXPECT_NEAR(s, plain, 5000 * 0.5 * std::ldexp(1.0, 1 - 38) + 1e-12);
  auto grown = terms;
  grown[1234] = 2.0;  // exactly the limit: does not fit
  bounded_sum(grown, bound, &fitted);
  EXPECT_FALSE(fitted);
  // No bound yet (first step): only all-zero terms fit.
  bounded_sum(std::vector<double>(10, 0.0), 0.0, &fitted);
  EXPECT_TRUE(fitted);
  bounded_sum(terms, 0.0, &fitted);
  EXPECT_FALSE(fitted);
}

// observe_and_add (the vectorised pass of the per-step damping sums) gives, bit for bit, the maximum
// and the integer sum of observe + add term by term: on random terms of every sign whose count is no
// multiple of any vector width, on exact halves of the grid (the rounding's ties, away from zero),
// -0.0 and zeros; and when a term is out of the int64 range, infinite or NaN (the pass falls back to
// the term-by-term path, llround for those terms; NaN leaves the maximum). The results are compared
// as integers and as bits.
TEST(Reductions, ObserveAndAddEqualsObserveThenAddTermByTerm) {
  auto check = [](const std::vector<double>& terms, double scale_bound) {
    SerialCommunicator comm;
    ExactSum one(1), each(1);
    one.scale_from_bound(std::span<const double>(&scale_bound, 1));
    each.scale_from_bound(std::span<const double>(&scale_bound, 1));
    one.observe(0, 0.25);  // a maximum from an earlier pass, which a smaller term must not lower
    each.observe(0, 0.25);
    one.observe_and_add(0, terms);
    for (double t : terms) {
      each.observe(0, t);
      each.add(0, t);
    }
    EXPECT_EQ(std::bit_cast<std::uint64_t>(one.local_max(0)), std::bit_cast<std::uint64_t>(each.local_max(0)));
    double a = NAN, b = NAN;
    const bool fa = one.finish_bounded(comm, std::span<double>(&a, 1));
    const bool fb = each.finish_bounded(comm, std::span<double>(&b, 1));
    EXPECT_EQ(fa, fb);
    if (!fa || !fb) {  // a term did not fit the bound (the solver re-sums): compare the integers anyway
      one.finish(comm, std::span<double>(&a, 1));
      each.finish(comm, std::span<double>(&b, 1));
    }
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a), std::bit_cast<std::uint64_t>(b));
  };
  auto terms = random_terms(4999, 1.7, 3);
  check(terms, 0.5);
  // Exact halves of the grid and signed zeros: the scale for bound 0.5 is 2^(62 - 24 - 2), so
  // k / 2^37 lands on k / 2 units.
  std::vector<double> ties;
  for (int k = -41; k <= 41; ++k) ties.push_back(std::ldexp(static_cast<double>(k), -37));
  ties.push_back(-0.0);
  ties.push_back(0.0);
  check(ties, 0.5);
  // A term beyond the cast's range (scaled), an infinity, a NaN: the fallback path.
  for (double odd : {3.0e8, -3.0e8, double(INFINITY), -double(INFINITY), double(NAN)}) {
    auto t = terms;
    t[2500] = odd;
    check(t, 0.5);
  }
  // Fewer terms than a vector, and none.
  check(std::vector<double>(terms.begin(), terms.begin() + 3), 0.5);
  check({}, 0.5);
}

// At most two collectives on an ordinary step (damping integer sum, end-of-step max), three on a step
// that measures the ratio and kinetic energy, while neither a remap nor a damping re-sum happens.
TEST(Reductions, CollectivesPerStep) {
  CaseSpec c = brick_wall_case(4, 3, 2, 2);
  CountingCommunicator comm;
  SolverHooks hooks;
  hooks.owns_gridpoint = [](Index) { return true; };  // the decomposed path (exact kinetic energy)
  Solver solver(c, comm, hooks);
  for (int k = 0; k < 200; ++k) solver.step(k % 10 == 0);  // past the first-step re-sum
  int ordinary = 0, measured = 0;
  for (int k = 0; k < 400; ++k) {
    const bool measure = k % 10 == 0;
    const auto remaps = solver.remaps();
    const auto resums = solver.damping_resums();
    const long before = comm.calls;
    solver.step(measure);
    if (solver.remaps() != remaps || solver.damping_resums() != resums) continue;
    EXPECT_EQ(comm.calls - before, measure ? 3 : 2) << "step " << solver.steps();
    ++(measure ? measured : ordinary);
  }
  // The comparison above must have run on most steps: re-sums are rare (growth beyond 4x in one step).
  EXPECT_GT(ordinary, 300);
  EXPECT_GT(measured, 30);
}

// The damping sums' bound is part of the state a restart needs to continue with the same bits: it
// survives the checkpoint, and the solver's state carries the global maxima of the last step.
TEST(Reductions, DampingBoundSurvivesCheckpoint) {
  CaseSpec c = brick_wall_case(2, 2, 2, 2);
  SerialCommunicator comm;
  Solver solver(c, comm);
  for (int k = 0; k < 20; ++k) solver.step(false);
  Checkpoint ck;
  checkpoint_from_model(c.model, ck);
  ck.solver = solver.state();
  ASSERT_GT(ck.solver.damping_bound[0], 0.0);  // the servo ran: the gridpoints move under gravity
  ASSERT_GT(ck.solver.damping_bound[1], 0.0);
  const std::string path = (std::filesystem::temp_directory_path() / "archdem_test_damping_bound.h5").string();
  write_checkpoint(ck, path);
  const Checkpoint back = read_checkpoint(path);
  std::filesystem::remove(path);
  EXPECT_EQ(back.solver.damping_bound, ck.solver.damping_bound);
}
