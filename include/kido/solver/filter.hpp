#pragma once
// The filter of Wächter & Biegler's line search (Ipopt): pairs (θ, φ) of constraint violation and barrier
// objective that a trial point must not be dominated by. Fixed capacity, so a line search never allocates.

#include <vector>

namespace kido {

class Filter {
 public:
  explicit Filter(std::size_t capacity = 256) { entries_.reserve(capacity); }
  void clear() { entries_.clear(); }
  std::size_t size() const { return entries_.size(); }
  /// Some entry has θ_F <= θ and φ_F <= φ: the point is no progress on either measure.
  bool dominates(double theta, double phi) const {
    for (const Entry& e : entries_)
      if (theta >= e.theta && phi >= e.phi) return true;
    return false;
  }
  /// Adds (θ, φ) and drops the entries it dominates; when full, the oldest entry goes.
  void add(double theta, double phi) {
    std::size_t kept = 0;
    for (const Entry& e : entries_)
      if (!(e.theta >= theta && e.phi >= phi)) entries_[kept++] = e;
    entries_.resize(kept);
    if (entries_.size() == entries_.capacity()) entries_.erase(entries_.begin());
    entries_.push_back({theta, phi});
  }

 private:
  struct Entry {
    double theta, phi;
  };
  std::vector<Entry> entries_;
};

}  // namespace kido
