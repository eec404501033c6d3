#include "pose/pair_table.hpp"

#include <algorithm>

namespace tofnav::pose {

PairTable::PairTable(const std::unordered_map<std::uint32_t, std::vector<ModelPair>>& lists) {
  keys_.reserve(lists.size());
  std::size_t total = 0;
  for (const auto& [key, list] : lists) {
    keys_.push_back(key);
    total += list.size();
  }
  std::sort(keys_.begin(), keys_.end());
  start_.reserve(keys_.size() + 1);
  pairs_.reserve(total);
  for (std::uint32_t key : keys_) {
    const std::vector<ModelPair>& list = lists.at(key);
    start_.push_back(std::uint32_t(pairs_.size()));
    pairs_.insert(pairs_.end(), list.begin(), list.end());
  }
  start_.push_back(std::uint32_t(pairs_.size()));
}

std::optional<PairTable> PairTable::from_parts(std::vector<std::uint32_t> keys,
                                               const std::vector<std::uint32_t>& counts,
                                               ModelPairs pairs) {
  if (keys.size() != counts.size() || pairs.size() > UINT32_MAX) return std::nullopt;
  PairTable t;
  t.start_.reserve(keys.size() + 1);
  std::uint64_t at = 0;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (counts[k] == 0 || (k > 0 && keys[k] <= keys[k - 1])) return std::nullopt;
    t.start_.push_back(std::uint32_t(at));
    at += counts[k];
    if (at > pairs.size()) return std::nullopt;
  }
  if (at != pairs.size()) return std::nullopt;
  t.start_.push_back(std::uint32_t(at));
  t.keys_ = std::move(keys);
  t.pairs_ = std::move(pairs);
  return t;
}

std::span<const ModelPair> PairTable::find(std::uint32_t key) const {
  const auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
  if (it == keys_.end() || *it != key) return {};
  return bucket(std::size_t(it - keys_.begin()));
}

std::span<const ModelPair> PairTable::bucket(std::size_t k) const {
  return {pairs_.data() + start_[k], pairs_.data() + start_[k + 1]};
}

std::vector<std::uint32_t> PairTable::counts() const {
  std::vector<std::uint32_t> counts(keys_.size());
  for (std::size_t k = 0; k < keys_.size(); ++k) counts[k] = start_[k + 1] - start_[k];
  return counts;
}

}  // namespace tofnav::pose
