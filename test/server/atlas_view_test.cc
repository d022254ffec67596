// AtlasView over a real SQLite database (":memory:"): what a refresh publishes, that published
// snapshots never change under a reader, and that a view never refreshed rebuilds on demand.
#include "atlas/server/atlas_view.h"

#include <gtest/gtest.h>

#include <functional>

#include "atlas/storage/atlas_db.h"

namespace atlas::server {
namespace {

storage::SubmapRecord Record(const std::string& id) {
  storage::SubmapRecord submap;
  submap.submap_id = id;
  submap.robot_id = "robot";
  submap.resolution = 0.1;
  submap.bounding_box.max = Eigen::Vector3d(1, 1, 1);
  return submap;
}

class AtlasViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{":memory:"});
    ASSERT_TRUE(db.ok()) << db.status();
    db_ = std::make_unique<LockedDb>(std::move(*db));
  }
  // Runs `write` and the refresh in one locked step, as the coordinator does.
  void Write(const std::function<absl::Status(storage::AtlasDb&)>& write) {
    const absl::Status status = db_->With([&](storage::AtlasDb& db) {
      if (absl::Status written = write(db); !written.ok()) return written;
      return view_.Refresh(db);
    });
    ASSERT_TRUE(status.ok()) << status;
  }
  int64_t LinkAB() {
    storage::EdgeRecord edge;
    edge.from_submap_id = "a";
    edge.to_submap_id = "b";
    edge.T_from_to(0, 3) = 2.0;
    edge.method = "manual";
    int64_t id = 0;
    Write([&](storage::AtlasDb& db) {
      auto stored = db.InsertEdge(edge);
      if (stored.ok()) id = stored->edge_id;
      return stored.status();
    });
    return id;
  }

  std::unique_ptr<LockedDb> db_;
  AtlasView view_;
};

TEST_F(AtlasViewTest, PublishesSubmapsEdgesAndAnchorsAfterEachWrite) {
  EXPECT_TRUE(view_.Snapshot()->nodes.empty());
  EXPECT_EQ(view_.generation(), 0u);
  for (const char* id : {"a", "b"}) {
    Write([&](storage::AtlasDb& db) {
      return db.InsertSubmapVersion(Record(id), "x", false).status();
    });
  }
  EXPECT_EQ(view_.generation(), 2u);
  const std::shared_ptr<const GraphModel> apart = view_.Snapshot();
  ASSERT_EQ(apart->nodes.size(), 2u);
  EXPECT_EQ(apart->components.size(), 2u);

  const int64_t edge_id = LinkAB();
  const std::shared_ptr<const GraphModel> joined = view_.Snapshot();
  ASSERT_EQ(joined->components.size(), 1u);
  EXPECT_EQ(joined->components[0].anchor_submap_id, "a");
  EXPECT_DOUBLE_EQ(joined->FindNode("b")->T_component_submap.translation().x(), 2.0);
  EXPECT_EQ(apart->components.size(), 2u);  // a snapshot taken before never changes

  Write([](storage::AtlasDb& db) { return db.PinAnchor("b"); });
  const std::shared_ptr<const GraphModel> anchored = view_.Snapshot();
  EXPECT_EQ(anchored->components[0].anchor_submap_id, "b");
  EXPECT_TRUE(anchored->components[0].anchor_pinned);
  EXPECT_DOUBLE_EQ(anchored->FindNode("a")->T_component_submap.translation().x(), -2.0);

  Write([&](storage::AtlasDb& db) {
    return db.SetEdgeStatus(edge_id, storage::EdgeStatus::kRejected);
  });
  const std::shared_ptr<const GraphModel> rejected = view_.Snapshot();
  EXPECT_EQ(rejected->components.size(), 2u);
  ASSERT_EQ(rejected->edges.size(), 1u);  // kept, not used
  EXPECT_EQ(rejected->edges[0].status, storage::EdgeStatus::kRejected);
}

TEST_F(AtlasViewTest, CurrentRebuildsAViewNeverRefreshed) {
  // Written behind the view's back: the view has never been refreshed.
  ASSERT_TRUE(db_->With([](storage::AtlasDb& db) {
                   return db.InsertSubmapVersion(Record("a"), "x", false).status();
                 })
                  .ok());
  EXPECT_TRUE(view_.Snapshot()->nodes.empty());
  auto current = view_.Current(*db_);
  ASSERT_TRUE(current.ok()) << current.status();
  ASSERT_EQ((*current)->nodes.size(), 1u);
  EXPECT_EQ(view_.generation(), 1u);
  // Fresh now: a second call publishes nothing new.
  ASSERT_TRUE(view_.Current(*db_).ok());
  EXPECT_EQ(view_.generation(), 1u);
}

}  // namespace
}  // namespace atlas::server
