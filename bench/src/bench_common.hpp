#pragma once
// Small helpers shared by the benchmark's translation units: wall-clock timing and order statistics.
// Deliberately free of pinocchio and crocoddyl headers, so every TU can include it cheaply.

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <vector>

namespace bench {

using Clock = std::chrono::steady_clock;

inline double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// Median, quartiles and range of a sample (linear interpolation between order statistics).
struct Summary {
  std::size_t count = 0;
  double median = 0, q1 = 0, q3 = 0, min = 0, max = 0;
};

inline double quantileOfSorted(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0;
  const double pos = p * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return sorted[lo] + frac * (sorted[hi] - sorted[lo]);
}

inline Summary summarize(std::vector<double> values) {
  Summary s;
  s.count = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  s.min = values.front();
  s.max = values.back();
  s.q1 = quantileOfSorted(values, 0.25);
  s.median = quantileOfSorted(values, 0.5);
  s.q3 = quantileOfSorted(values, 0.75);
  return s;
}

/// Median per-call time in microseconds of `fn`, measured as `samples` batches of `batch` calls each.
template <typename Fn>
Summary timePerCallMicroseconds(Fn&& fn, int samples, int batch) {
  std::vector<double> per_call;
  per_call.reserve(samples);
  for (int s = 0; s < samples; ++s) {
    const auto start = Clock::now();
    for (int b = 0; b < batch; ++b) fn(b);
    per_call.push_back(1e3 * millisecondsSince(start) / batch);
  }
  return summarize(std::move(per_call));
}

}  // namespace bench
