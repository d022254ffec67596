#include "key_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <unordered_map>
#include <vector>

#include "column_sums.h"

namespace atlas::alignment {
namespace {

// Indices are dense and in first-seen order, through many growths, for keys of any bits.
TEST(KeyIndexTest, MatchesAMapOfFirstSeenIndices) {
  std::mt19937_64 rng(3);
  std::vector<uint64_t> keys = {0, ~uint64_t{0}, 1, 1ULL << 63};
  for (int i = 0; i < 20000; ++i) keys.push_back(rng() % 5000 == 0 ? 0 : rng() % 30000);
  KeyIndex index;
  std::unordered_map<uint64_t, uint32_t> reference;
  for (const uint64_t key : keys) {
    bool inserted = false;
    const uint32_t got = index.Insert(key, &inserted);
    const auto [it, fresh] = reference.try_emplace(key, static_cast<uint32_t>(reference.size()));
    EXPECT_EQ(inserted, fresh);
    ASSERT_EQ(got, it->second) << key;
  }
  EXPECT_EQ(index.size(), reference.size());
  for (const auto& [key, value] : reference) EXPECT_EQ(index.Find(key), value);
  EXPECT_EQ(index.Find(30001), -1);
}

TEST(KeyIndexTest, EmptyFindsNothing) {
  const KeyIndex index(1000);
  EXPECT_EQ(index.size(), 0u);
  EXPECT_EQ(index.Find(0), -1);
}

// Columns sit at their points' weighted centre, keep the total weight, and do not depend on the
// order points came in (the search must give the same answer for the same maps).
TEST(ColumnSumsTest, WeightedCentresInAnyOrder) {
  std::vector<Column> raw = {{{0.01f, 0.01f}, 1.0f},
                             {{0.03f, 0.05f}, 3.0f},
                             {{-0.05f, 0.02f}, 2.0f},
                             {{0.5f, 0.5f}, 0.5f},
                             {{0.09f, 0.09f}, 0.0f}};
  const std::vector<Column> columns = Aggregate(raw, 0.1);
  ASSERT_EQ(columns.size(), 3u);
  EXPECT_FLOAT_EQ(columns[0].xy.x(), -0.05f);  // sorted by x
  EXPECT_NEAR(columns[1].xy.x(), (0.01f * 1 + 0.03f * 3 + 0.09f * 0) / 4, 1e-6);
  EXPECT_NEAR(columns[1].xy.y(), (0.01f * 1 + 0.05f * 3 + 0.09f * 0) / 4, 1e-6);
  EXPECT_FLOAT_EQ(columns[1].weight, 4.0f);
  std::reverse(raw.begin(), raw.end());
  const std::vector<Column> again = Aggregate(raw, 0.1);
  ASSERT_EQ(again.size(), columns.size());
  for (size_t i = 0; i < again.size(); ++i) {
    EXPECT_NEAR(again[i].xy.x(), columns[i].xy.x(), 1e-6);
    EXPECT_NEAR(again[i].xy.y(), columns[i].xy.y(), 1e-6);
    EXPECT_FLOAT_EQ(again[i].weight, columns[i].weight);
  }
}

}  // namespace
}  // namespace atlas::alignment
