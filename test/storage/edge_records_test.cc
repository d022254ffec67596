// Edges as schema version 2 stores them: end versions, information, statuses, pins and
// superseded_by; GetEdge and ListEdgesOf. On ":memory:" and on a file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include "storage_test_util.h"

namespace atlas::storage {
namespace {

using ::testing::HasSubstr;
using testing_util::AtlasDbTest;
using testing_util::MakeEdge;

class EdgeRecordsTest : public AtlasDbTest {};
STORAGE_INSTANTIATE_ALL_BACKENDS(EdgeRecordsTest);

bool SameBits(const Information6d& a, const Information6d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 36) == 0;
}

// Every entry differs and several need their exact bits: -0.0, a denormal, extremes.
Information6d AwkwardInformation() {
  Information6d information;
  for (int row = 0; row < 6; ++row) {
    for (int col = 0; col < 6; ++col) information(row, col) = 1.0 / (1 + row * 6 + col);
  }
  information(0, 5) = -0.0;
  information(5, 0) = 5e-324;
  information(2, 3) = 1.7976931348623157e308;
  information(3, 2) = -1e-300;
  return information;
}

TEST_P(EdgeRecordsTest, EveryFieldRoundTripsAndInformationIsBitExact) {
  Insert("a", "r1");
  Insert("a", "r1");
  Insert("b", "r2");
  const int64_t replacement = AddEdge("a", "b");
  EdgeRecord edge = MakeEdge("a", "b", "relative");
  edge.from_version = 1;  // the older version of a, explicitly
  edge.information = AwkwardInformation();
  edge.status = EdgeStatus::kSuperseded;
  edge.superseded_by = replacement;
  edge.pinned = true;
  edge.scores = {{"fitness", 0.25}};
  ASSERT_OK_AND_ASSIGN(const EdgeRecord stored, db().InsertEdge(edge));
  EXPECT_EQ(stored.from_version, 1u);
  EXPECT_EQ(stored.to_version, 1u);  // 0 = latest of b

  ASSERT_OK_AND_ASSIGN(const EdgeRecord got, db().GetEdge(stored.edge_id));
  EXPECT_EQ(got.edge_id, stored.edge_id);
  EXPECT_EQ(got.from_submap_id, "a");
  EXPECT_EQ(got.from_version, 1u);
  EXPECT_EQ(got.to_submap_id, "b");
  EXPECT_EQ(got.to_version, 1u);
  EXPECT_EQ(got.T_from_to, edge.T_from_to);
  EXPECT_TRUE(SameBits(got.information, edge.information));
  EXPECT_EQ(got.method, "relative");
  EXPECT_EQ(got.scores, edge.scores);
  EXPECT_EQ(got.status, EdgeStatus::kSuperseded);
  EXPECT_TRUE(got.pinned);
  EXPECT_EQ(got.superseded_by, replacement);
  EXPECT_EQ(got.created_unix_ms, 1000);

  ASSERT_OK_AND_ASSIGN(const EdgeRecord plain, db().GetEdge(replacement));
  EXPECT_EQ(plain.from_version, 2u);  // 0 = latest of a
  EXPECT_TRUE(SameBits(plain.information, Information6d::Zero()));
  EXPECT_FALSE(plain.pinned);
  EXPECT_EQ(plain.superseded_by, 0);
}

TEST_P(EdgeRecordsTest, EveryStatusRoundTripsAndOnlyAcceptedAndUnverifiedAreUsable) {
  Insert("a", "r1");
  Insert("b", "r1");
  const int64_t replacement = AddEdge("a", "b");
  for (const EdgeStatus status : {EdgeStatus::kAccepted, EdgeStatus::kRejected,
                                  EdgeStatus::kSuperseded, EdgeStatus::kUnverified}) {
    EdgeRecord edge = MakeEdge("b", "a");
    edge.status = status;
    if (status == EdgeStatus::kSuperseded) edge.superseded_by = replacement;
    ASSERT_OK_AND_ASSIGN(const EdgeRecord stored, db().InsertEdge(edge));
    ASSERT_OK_AND_ASSIGN(const EdgeRecord got, db().GetEdge(stored.edge_id));
    EXPECT_EQ(got.status, status);
  }
  EXPECT_TRUE(IsUsable(EdgeStatus::kAccepted));
  EXPECT_TRUE(IsUsable(EdgeStatus::kUnverified));
  EXPECT_FALSE(IsUsable(EdgeStatus::kRejected));
  EXPECT_FALSE(IsUsable(EdgeStatus::kSuperseded));
}

TEST_P(EdgeRecordsTest, EndVersionsMustBeStored) {
  Insert("a", "r1");
  Insert("b", "r1");
  EdgeRecord edge = MakeEdge("a", "b");
  edge.to_version = 2;
  const absl::StatusOr<EdgeRecord> missing = db().InsertEdge(edge);
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("submap 'b' version 2 not found"));
  Insert("b", "r1");
  ASSERT_OK_AND_ASSIGN(const EdgeRecord stored, db().InsertEdge(edge));
  EXPECT_EQ(stored.to_version, 2u);
}

TEST_P(EdgeRecordsTest, InvalidInformationAndSupersededByAreRefused) {
  Insert("a", "r1");
  Insert("b", "r1");
  const int64_t existing = AddEdge("a", "b");
  EdgeRecord nan_information = MakeEdge("a", "b");
  nan_information.information(4, 4) = std::numeric_limits<double>::quiet_NaN();
  const absl::StatusOr<EdgeRecord> nan = db().InsertEdge(nan_information);
  EXPECT_EQ(nan.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(nan.status().message(), HasSubstr("information"));

  EdgeRecord superseded_by_nothing = MakeEdge("a", "b");
  superseded_by_nothing.status = EdgeStatus::kSuperseded;
  EXPECT_EQ(db().InsertEdge(superseded_by_nothing).status().code(),
            absl::StatusCode::kInvalidArgument);
  EdgeRecord accepted_but_superseded = MakeEdge("a", "b");
  accepted_but_superseded.superseded_by = existing;
  EXPECT_EQ(db().InsertEdge(accepted_but_superseded).status().code(),
            absl::StatusCode::kInvalidArgument);
  EdgeRecord superseded_by_ghost = MakeEdge("a", "b");
  superseded_by_ghost.status = EdgeStatus::kSuperseded;
  superseded_by_ghost.superseded_by = existing + 100;
  const absl::StatusOr<EdgeRecord> ghost = db().InsertEdge(superseded_by_ghost);
  EXPECT_EQ(ghost.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(ghost.status().message(), HasSubstr("edge " + std::to_string(existing + 100)));
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db().CountAll());
  EXPECT_EQ(counts.edges, 1u);
}

TEST_P(EdgeRecordsTest, GetEdgeOfAnUnknownIdIsNotFoundNamingIt) {
  const absl::StatusOr<EdgeRecord> missing = db().GetEdge(4242);
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("edge 4242"));
}

TEST_P(EdgeRecordsTest, ListEdgesOfReturnsBothDirectionsWithScoresInIdOrder) {
  for (const char* id : {"a", "b", "c", "d"}) Insert(id, "r1");
  const int64_t a_b = AddEdge("a", "b");
  AddEdge("c", "d");
  EdgeRecord scored = MakeEdge("c", "a");
  scored.scores = {{"fitness", 0.5}, {"rmse", 0.02}};
  ASSERT_OK_AND_ASSIGN(const EdgeRecord c_a, db().InsertEdge(scored));
  AddEdge("b", "d");
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> of_a, db().ListEdgesOf("a"));
  ASSERT_EQ(of_a.size(), 2u);
  EXPECT_EQ(of_a[0].edge_id, a_b);
  EXPECT_EQ(of_a[1].edge_id, c_a.edge_id);
  EXPECT_EQ(of_a[1].scores, scored.scores);
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> of_ghost, db().ListEdgesOf("ghost"));
  EXPECT_TRUE(of_ghost.empty());
}

TEST_P(EdgeRecordsTest, SetEdgeStatusAndPinned) {
  Insert("a", "r1");
  Insert("b", "r1");
  const int64_t hint = AddEdge("a", "b", "relative");
  const int64_t refined = AddEdge("a", "b", "refine/icp");
  ASSERT_STATUS_OK(db().SetEdgeStatus(hint, EdgeStatus::kSuperseded, refined));
  ASSERT_OK_AND_ASSIGN(EdgeRecord got, db().GetEdge(hint));
  EXPECT_EQ(got.status, EdgeStatus::kSuperseded);
  EXPECT_EQ(got.superseded_by, refined);

  ASSERT_STATUS_OK(db().SetEdgeStatus(hint, EdgeStatus::kUnverified));
  ASSERT_OK_AND_ASSIGN(got, db().GetEdge(hint));
  EXPECT_EQ(got.status, EdgeStatus::kUnverified);
  EXPECT_EQ(got.superseded_by, 0);  // cleared with the status

  ASSERT_STATUS_OK(db().SetEdgePinned(refined, true));
  ASSERT_OK_AND_ASSIGN(got, db().GetEdge(refined));
  EXPECT_TRUE(got.pinned);
  ASSERT_STATUS_OK(db().SetEdgePinned(refined, false));
  ASSERT_OK_AND_ASSIGN(got, db().GetEdge(refined));
  EXPECT_FALSE(got.pinned);

  const absl::Status unknown = db().SetEdgeStatus(9999, EdgeStatus::kRejected);
  EXPECT_EQ(unknown.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(unknown.message(), HasSubstr("edge 9999"));
  EXPECT_EQ(db().SetEdgePinned(9999, true).code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(db().SetEdgeStatus(hint, EdgeStatus::kSuperseded, 9999).code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(db().SetEdgeStatus(hint, EdgeStatus::kSuperseded, hint).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(db().SetEdgeStatus(hint, EdgeStatus::kSuperseded).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(db().SetEdgeStatus(hint, EdgeStatus::kAccepted, refined).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(db().SetEdgeStatus(hint, static_cast<EdgeStatus>(9)).code(),
            absl::StatusCode::kInvalidArgument);
  ASSERT_OK_AND_ASSIGN(got, db().GetEdge(hint));
  EXPECT_EQ(got.status, EdgeStatus::kUnverified);  // the refused changes left it alone
}

}  // namespace
}  // namespace atlas::storage
