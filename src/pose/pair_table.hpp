#pragma once
// The model's table of oriented point pairs by quantised descriptor, flat: sorted keys, one
// offset per key and every pair in key order. A lookup is a binary search; a cached model is
// three arrays to copy, not a hash map of millions of small vectors to allocate.

#include <cstdint>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

#include "core/huge_pages.hpp"

namespace tofnav::pose {

/// A pair of model points (indices into Model::points).
struct ModelPair {
  std::uint32_t i = 0, j = 0;
};

/// Millions of pairs, filled at once: in huge pages (core/huge_pages.hpp).
using ModelPairs = std::vector<ModelPair, HugePageAllocator<ModelPair>>;

class PairTable {
 public:
  PairTable() = default;
  /// From per-key lists; the order within each list is kept.
  explicit PairTable(const std::unordered_map<std::uint32_t, std::vector<ModelPair>>& lists);
  /// From its parts: keys strictly increasing, counts (one per key, none zero) summing to
  /// pairs.size(); nothing when they are not.
  static std::optional<PairTable> from_parts(std::vector<std::uint32_t> keys,
                                             const std::vector<std::uint32_t>& counts,
                                             ModelPairs pairs);

  /// The pairs with descriptor `key`, in the order they were given; empty when none.
  std::span<const ModelPair> find(std::uint32_t key) const;
  bool empty() const { return keys_.empty(); }
  std::size_t key_count() const { return keys_.size(); }
  const std::vector<std::uint32_t>& keys() const { return keys_; }
  /// The pairs of keys()[k].
  std::span<const ModelPair> bucket(std::size_t k) const;
  /// Per key, its number of pairs.
  std::vector<std::uint32_t> counts() const;
  /// Every pair, in key order.
  const ModelPairs& pairs() const { return pairs_; }

 private:
  std::vector<std::uint32_t> keys_;
  std::vector<std::uint32_t> start_;  ///< per key its first pair; then pairs_.size()
  ModelPairs pairs_;
};

}  // namespace tofnav::pose
