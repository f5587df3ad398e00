#pragma once
// The one interface between the solver and inter-rank communication (ExaMiniMD style), also the one
// through which the results file (src/io) agrees on failures. The MPI implementation, MpiCommunicator,
// lives in src/parallel/, the only code that includes <mpi.h> or calls MPI (ctest unit.layering checks
// it); SerialCommunicator lets the same solver run without MPI. Physics kernels never see this.
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "archdem/fixed_point.hpp"

namespace archdem {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Element-wise reductions over ranks, in place. Max/min are exact in any order.
  virtual void max(std::span<double> v) = 0;
  virtual void min(std::span<double> v) = 0;
  // Integer sums are exact in any order: the base of reproducible floating-point sums (ExactSum).
  virtual void sum(std::span<std::int64_t> v) = 0;
  virtual void barrier() = 0;
  // Collective stop on error: every rank must call it when one rank fails (no MPI hang).
  virtual bool any(bool flag) = 0;
};

class SerialCommunicator final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void max(std::span<double>) override {}
  void min(std::span<double>) override {}
  void sum(std::span<std::int64_t>) override {}
  void barrier() override {}
  bool any(bool flag) override { return flag; }
};

// Reproducible global sums of per-entity terms: each term is rounded to a fixed-point grid set by the
// global maximum magnitude, the integers are summed exactly. The result depends only on the set of
// terms, never on their order or on how they are split over ranks (docs/parallel.md).
// Relative resolution: 2^-(62 - log2(max_terms)) of the largest term.
class ExactSum {
 public:
  static constexpr int kMax = 8;
  explicit ExactSum(int nquantities, double max_terms = 1 << 24);
  // Pass 1: the largest magnitude of quantity q among the local terms.
  void observe(int q, double term) {
    const double a = term < 0 ? -term : term;
    if (a > amax_[q]) amax_[q] = a;
  }
  void agree_scale(Communicator& comm);  // global max -> fixed-point scale (collective)
  // agree_scale without its collective, for a caller that reduces the maxima together with other
  // values: global_max[q] is the maximum over ranks of local_max(q).
  double local_max(int q) const { return amax_[q]; }
  void scale_from_max(std::span<const double> global_max);
  // One pass, no max collective: the scale from a bound every rank already holds (e.g. the global
  // maximum of the same quantity one step earlier), with kBoundHeadroomBits of room for growth. Call
  // it before the terms; observe every term that is added, so that finish_bounded can tell whether
  // all of them fitted. Resolution: that of agree_scale for a largest term of 2^kBoundHeadroomBits x bound.
  static constexpr int kBoundHeadroomBits = 2;
  void scale_from_bound(std::span<const double> bound);
  // finish() after scale_from_bound: one integer sum collective, which also counts the ranks on which a
  // term did not fit. False (out untouched) when one did not, on any rank: the caller then falls back
  // to agree_scale, adds the terms again and calls finish (a decision on the global set of terms, so
  // the result stays independent of the partition).
  bool finish_bounded(Communicator& comm, std::span<double> out);
  // Pass 2: add a term of quantity q (after agree_scale). Inline: it runs per gridpoint per step.
  void add(int q, double term) { acc_[q] = wrapping_add(acc_[q], round_half_away(term * scale_[q])); }
  // observe + add of every term, in one tight loop with the maximum and the integer sum in registers
  // (the per-step damping sums: per-term member updates cost a load-store chain and the rounding
  // branches mispredicted half the time). The same result as observe and add term by term.
  void observe_and_add(int q, std::span<const double> terms);
  void finish(Communicator& comm, std::span<double> out);  // collective
  // finish, with the integers `with` (at most kMaxWith) summed over ranks in the same collective.
  static constexpr int kMaxWith = 16;
  void finish(Communicator& comm, std::span<double> out, std::span<std::int64_t> with);
 private:
  // std::llround without the library call (fixed_point.hpp); out of range or NaN: llround itself.
  static std::int64_t round_half_away(double x) {
    if (!(x > -9.0e18 && x < 9.0e18)) [[unlikely]] return std::llround(x);
    return round_half_away_in_range(x);
  }
  // Integer sums wrap instead of overflowing (undefined behaviour): in range they never wrap, and a
  // sum with a term out of range (an infinite or NaN force: the run is failing) is garbage either way.
  static std::int64_t wrapping_add(std::int64_t a, std::int64_t b) {
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(a) + static_cast<std::uint64_t>(b));
  }
  int n_;
  double headroom_;
  double amax_[kMax] = {};
  double scale_[kMax] = {};
  double limit_[kMax] = {};  // scale_from_bound: terms of magnitude >= limit do not fit
  std::int64_t acc_[kMax] = {};
};

}  // namespace archdem
