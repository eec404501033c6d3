// The flat lookup structures of unorganised-cloud detection against what they replace: the
// radius grid against a brute-force nearest neighbour (and so the kd-tree it stands in for),
// the pair table against the per-key lists it is built from.
#include <random>

#include <gtest/gtest.h>

#include "pose/pair_table.hpp"
#include "pose/radius_grid.hpp"

namespace tofnav::pose {
namespace {

std::uint32_t brute_nearest(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& x) {
  std::uint32_t best = 0;
  for (std::uint32_t i = 1; i < points.size(); ++i)
    if ((points[i] - x).squaredNorm() < (points[best] - x).squaredNorm()) best = i;
  return best;
}

// Queries inside, at the border and outside the points' box; radius 4 mm on 3000 points in a
// 100 mm cube: about half the queries have a point within the radius.
TEST(RadiusGrid, GivesTheNearestPointWheneverItIsWithinTheRadius) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-50, 50), wide(-60, 60);
  std::vector<Eigen::Vector3f> points(3000);
  for (auto& p : points) p = {u(rng), u(rng), u(rng)};
  const float radius = 4;
  int within = 0, none = 0;
  for (const std::size_t max_cells : {std::size_t(1) << 24, std::size_t(64)}) {
    const RadiusGrid grid(points, radius, max_cells);  // 64 cells: cells far wider than 4 mm
    for (int q = 0; q < 2000; ++q) {
      const Eigen::Vector3f x(wide(rng), wide(rng), wide(rng));
      const std::uint32_t best = brute_nearest(points, x);
      const float best_sq = (points[best] - x).squaredNorm();
      std::uint32_t got = 0;
      float d_sq = 0;
      const bool found = grid.nearest_within(x, got, d_sq);
      ASSERT_EQ(found, best_sq <= radius * radius) << q;
      if (!found) {
        ++none;
        continue;
      }
      ++within;
      EXPECT_EQ(got, best);
      EXPECT_FLOAT_EQ(d_sq, best_sq);
    }
  }
  EXPECT_GT(within, 200);
  EXPECT_GT(none, 200);
}

TEST(RadiusGrid, EmptyOrNonFiniteFindsNothing) {
  std::uint32_t i = 0;
  float d = 0;
  EXPECT_FALSE(RadiusGrid({}, 2).nearest_within(Eigen::Vector3f::Zero(), i, d));
  const RadiusGrid grid({Eigen::Vector3f::Zero()}, 2);
  EXPECT_TRUE(grid.nearest_within(Eigen::Vector3f(1, 0, 0), i, d));
  EXPECT_FALSE(grid.nearest_within(Eigen::Vector3f(NAN, 0, 0), i, d));
  EXPECT_FALSE(grid.nearest_within(Eigen::Vector3f(2.5f, 0, 0), i, d));
}

TEST(PairTable, FindsEachKeysListInItsOrder) {
  std::unordered_map<std::uint32_t, std::vector<ModelPair>> lists;
  std::mt19937 rng(9);
  for (std::uint32_t n = 0; n < 5000; ++n) {
    const std::uint32_t key = rng() % 700 * 13;
    lists[key].push_back({n, std::uint32_t(rng() % 100)});
  }
  const PairTable table(lists);
  ASSERT_EQ(table.key_count(), lists.size());
  std::size_t total = 0;
  for (const auto& [key, list] : lists) {
    const auto found = table.find(key);
    ASSERT_EQ(found.size(), list.size()) << key;
    for (std::size_t k = 0; k < list.size(); ++k) {
      EXPECT_EQ(found[k].i, list[k].i);
      EXPECT_EQ(found[k].j, list[k].j);
    }
    total += list.size();
  }
  EXPECT_EQ(table.pairs().size(), total);
  EXPECT_TRUE(table.find(1).empty());  // 1 is no multiple of 13
  EXPECT_TRUE(table.find(700 * 13).empty());
}

TEST(PairTable, PartsThatBreakItsOrderAreRefused) {
  const ModelPairs three{{0, 1}, {1, 2}, {2, 0}};
  ASSERT_TRUE(PairTable::from_parts({4, 9}, {1, 2}, three));
  const PairTable good = *PairTable::from_parts({4, 9}, {1, 2}, three);
  EXPECT_EQ(good.find(9).size(), 2u);
  EXPECT_EQ(good.find(9)[0].i, 1u);
  EXPECT_FALSE(PairTable::from_parts({9, 4}, {1, 2}, three));      // keys not increasing
  EXPECT_FALSE(PairTable::from_parts({4, 4}, {1, 2}, three));      // a key repeated
  EXPECT_FALSE(PairTable::from_parts({4, 9}, {1, 1}, three));      // counts short of the pairs
  EXPECT_FALSE(PairTable::from_parts({4, 9}, {2, 2}, three));      // counts beyond them
  EXPECT_FALSE(PairTable::from_parts({4, 9}, {0, 3}, three));      // an empty key
  EXPECT_FALSE(PairTable::from_parts({4, 9, 11}, {1, 2}, three));  // a key without a count
}

}  // namespace
}  // namespace tofnav::pose
