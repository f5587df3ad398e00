#include <algorithm>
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
  double amax = amax_[q];
  const double scale = scale_[q];
  std::int64_t acc = acc_[q];
  for (const double term : terms) {
    const double a = term < 0 ? -term : term;
    amax = a > amax ? a : amax;
    acc += round_half_away(term * scale);
  }
  amax_[q] = amax;
  acc_[q] = acc;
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
