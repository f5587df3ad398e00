#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "archdem/communicator.hpp"

namespace archdem {

ExactSum::ExactSum(int nquantities, double max_terms) : n_(nquantities) {
  if (n_ < 1 || n_ > kMax) throw std::invalid_argument("ExactSum: bad number of quantities");
  // Each quantised term is below 2^(62 - log2 max_terms) in magnitude so the int64 sum cannot overflow.
  headroom_ = std::ldexp(1.0, 62 - static_cast<int>(std::ceil(std::log2(max_terms))));
}

void ExactSum::agree_scale(Communicator& comm) {
  comm.max(std::span<double>(amax_, n_));
  scale_from_max(std::span<const double>(amax_, n_));
}

void ExactSum::scale_from_max(std::span<const double> global_max) {
  for (int q = 0; q < n_; ++q) {
    amax_[q] = global_max[q];
    if (amax_[q] > 0 && std::isfinite(amax_[q])) {
      int e;
      std::frexp(amax_[q], &e);  // amax < 2^e
      scale_[q] = headroom_ / std::ldexp(1.0, e);  // a power of two: scaling is exact
    } else {
      scale_[q] = 0.0;
    }
    acc_[q] = 0;
  }
}

void ExactSum::scale_from_bound(std::span<const double> bound) {
  for (int q = 0; q < n_; ++q) {
    if (bound[q] > 0 && std::isfinite(bound[q])) {
      int e;
      std::frexp(bound[q], &e);  // bound < 2^e
      limit_[q] = std::ldexp(1.0, e + kBoundHeadroomBits);
      scale_[q] = headroom_ / limit_[q];  // |term| < limit: |term x scale| < headroom, as in agree_scale
    } else {
      limit_[q] = 0.0;  // no usable bound: any nonzero term takes the fallback
      scale_[q] = 0.0;
    }
    acc_[q] = 0;
  }
}

bool ExactSum::finish_bounded(Communicator& comm, std::span<double> out) {
  std::int64_t buf[kMax + 1];
  bool misfit = false;
  for (int q = 0; q < n_; ++q) {
    buf[q] = acc_[q];
    misfit = misfit || (amax_[q] > 0 && !(amax_[q] < limit_[q]));
  }
  buf[n_] = misfit ? 1 : 0;
  comm.sum(std::span<std::int64_t>(buf, n_ + 1));
  if (buf[n_] != 0) return false;
  for (int q = 0; q < n_; ++q) {
    acc_[q] = buf[q];
    out[q] = scale_[q] > 0 ? static_cast<double>(acc_[q]) / scale_[q] : 0.0;
  }
  return true;
}

void ExactSum::observe_and_add(int q, std::span<const double> terms) {
  // One branch-free pass that the compiler vectorises (the per-step damping sums run it over every
  // gridpoint): the maximum, the in-range flag and the integer sum. An integer sum does not depend on
  // the order of its terms, so the vector lanes give the bits of the term-by-term sum. A term out of
  // the cast's range (or NaN) is summed as 0 here and the pass is redone term by term, where
  // round_half_away takes llround's path for it.
  // The maximum of |term| as the maximum of its bit pattern: for doubles >= 0 the integer order of
  // the bits is the numeric order, and an integer maximum vectorises where a double one may not (it
  // must keep the scalar select's NaN rule). NaN terms count as 0, i.e. they leave the maximum, as
  // observe's a > amax_ does.
  std::int64_t amax_bits = 0;
  const double scale = scale_[q];
  std::uint64_t acc = 0;  // unsigned: wraps as wrapping_add does (a sum in range never wraps)
  int out_of_range = 0;
  for (const double term : terms) {
    const double a = std::fabs(term);
    amax_bits = std::max(amax_bits, a == a ? std::bit_cast<std::int64_t>(a) : std::int64_t{0});
    const double x = term * scale;
    const int ok = (x > -9.0e18) & (x < 9.0e18);
    out_of_range |= ok ^ 1;
    acc += static_cast<std::uint64_t>(round_half_away_in_range(ok ? x : 0.0));
  }
  const double amax = std::bit_cast<double>(amax_bits);
  if (amax > amax_[q]) amax_[q] = amax;
  if (!out_of_range) {
    acc_[q] = wrapping_add(acc_[q], static_cast<std::int64_t>(acc));
    return;
  }
  for (const double term : terms) acc_[q] = wrapping_add(acc_[q], round_half_away(term * scale));
}

void ExactSum::finish(Communicator& comm, std::span<double> out, std::span<std::int64_t> with) {
  if (with.size() > static_cast<std::size_t>(kMaxWith)) throw std::invalid_argument("ExactSum::finish: too many integers");
  std::int64_t buf[kMax + kMaxWith];
  std::copy(acc_, acc_ + n_, buf);
  std::copy(with.begin(), with.end(), buf + n_);
  comm.sum(std::span<std::int64_t>(buf, n_ + with.size()));
  std::copy(buf, buf + n_, acc_);
  std::copy(buf + n_, buf + n_ + with.size(), with.begin());
  for (int q = 0; q < n_; ++q)
    out[q] = scale_[q] > 0 ? static_cast<double>(acc_[q]) / scale_[q] : (std::isfinite(amax_[q]) ? 0.0 : NAN);
}

void ExactSum::finish(Communicator& comm, std::span<double> out) {
  comm.sum(std::span<std::int64_t>(acc_, n_));
  for (int q = 0; q < n_; ++q)
    out[q] = scale_[q] > 0 ? static_cast<double>(acc_[q]) / scale_[q] : (std::isfinite(amax_[q]) ? 0.0 : NAN);
}

}  // namespace archdem
