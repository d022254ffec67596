// End-to-end test of the real atlasd: submaps cut from a real map (geb079) with known poses are
// uploaded with relative and odometry hints, a region is queried and compared voxel by voxel with
// the original map, atlasd is restarted (SIGTERM) and must serve the same atlas, a second atlasd
// on the same database must refuse to start, and after a kill -9 queued work must still run.
//
// The poses are quarter turns about z plus whole-voxel translations: they map voxel centres onto
// voxel centres, so moving a submap and moving it back is exact and any difference is a real
// error, not resampling. (Arbitrary rotations are covered by the alignment library's own tests.)
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <map>
#include <thread>

#include "atlas/alignment/box.h"
#include "atlas/alignment/octree_codec.h"
#include "atlas/alignment/octree_transform.h"
#include "atlas/storage/atlas_db.h"
#include "atlas/v1/atlas.grpc.pb.h"
#include "atlasd_process.h"

namespace atlas::integration {
namespace {

using alignment::Box;
using alignment::Transform;

constexpr auto kWait = std::chrono::seconds(30);

v1::Matrix4 MatrixProto(const Eigen::Matrix4d& m) {
  v1::Matrix4 out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out.add_m(m(r, c));
  }
  return out;
}

struct Cut {
  std::string id;
  std::string robot;
  Box crop_map;            // the part of the original map this submap holds
  Transform T_map_submap;  // ground truth
  std::string bytes;       // .bt of the submap in its own frame
};

class AtlasdIntegrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "atlasd_integration_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    db_ = dir_ + "/atlas.db";

    const std::string bytes = ReadWholeFile(std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt");
    auto original = alignment::DecodeOctree(bytes, alignment::OctreeFormat::kBinary);
    ASSERT_TRUE(original.ok()) << original.status();
    original_ = std::move(*original);
    resolution_ = original_->getResolution();
    bounds_ = alignment::Summarize(*original_).known_bounds;
    ASSERT_TRUE(bounds_.IsValid());
  }
  void TearDown() override {
    for (auto* process : {&first_, &second_}) {
      if (process->pid > 0) StopAtlasd(*process, SIGKILL, std::chrono::seconds(10));
    }
    if (HasFailure()) {  // keep the logs of a failed run where they can be read
      std::cout << "[ logs     ] atlasd logs kept in " << dir_ << "\n";
      return;
    }
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  // Quarter turns about z, then whole-voxel steps: voxel centres land on voxel centres.
  Transform GridPose(int quarter_turns, int nx, int ny, int nz) const {
    Transform t = Transform::Identity();
    t.translate(Eigen::Vector3d(nx, ny, nz) * resolution_);
    t.rotate(Eigen::AngleAxisd(quarter_turns * M_PI / 2.0, Eigen::Vector3d::UnitZ()));
    // Remove the 1e-17 noise of cos(pi/2) so the rotation is an exact permutation.
    t.matrix().topLeftCorner<3, 3>() = t.matrix().topLeftCorner<3, 3>().array().round().matrix();
    return t;
  }

  // Fraction f in [0, 1] of the map's extent along an axis.
  double At(int axis, double f) const {
    return bounds_.min[axis] + f * (bounds_.max[axis] - bounds_.min[axis]);
  }
  Box Slab(double x0, double x1, double y0, double y1) const {
    return Box::FromCorners(Eigen::Vector3d(At(0, x0), At(1, y0), bounds_.min.z() - 1.0),
                            Eigen::Vector3d(At(0, x1), At(1, y1), bounds_.max.z() + 1.0));
  }

  Cut MakeCut(const std::string& id, const std::string& robot, const Box& crop_map,
              const Transform& T_map_submap) {
    alignment::OctreeTransformParams crop;
    crop.crop_dst = &crop_map;
    auto cropped = alignment::TransformOctree(*original_, Transform::Identity(), crop);
    auto moved = alignment::TransformOctree(*cropped, T_map_submap.inverse());
    EXPECT_GT(moved->size(), 100u) << id;
    return Cut{id, robot, crop_map, T_map_submap,
               alignment::EncodeOctree(*moved, alignment::OctreeFormat::kBinary)};
  }

  void Start(AtlasdProcess* process, const std::string& name,
             const std::vector<std::string>& extra_args = {}) {
    std::vector<std::string> args = {"--db", db_, "--listen", "127.0.0.1:0", "--workers", "2"};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    *process = SpawnAtlasd(ATLASD_PATH, args, dir_ + "/" + name, kWait);
    ASSERT_GT(process->pid, 0) << ReadWholeFile(process->stderr_path);
    ASSERT_FALSE(process->address.empty()) << ReadWholeFile(process->stderr_path);
    EXPECT_NE(ReadWholeFile(process->stdout_path).find("atlasd listening on " + process->address),
              std::string::npos);
    stub_ = v1::AtlasService::NewStub(
        grpc::CreateChannel(process->address, grpc::InsecureChannelCredentials()));
  }

  uint64_t Upload(const Cut& cut, const v1::PoseHint& hint) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + kWait);
    v1::UploadSubmapResponse response;
    auto writer = stub_->UploadSubmap(&context, &response);
    v1::UploadSubmapRequest message;
    v1::UploadHeader* header = message.mutable_header();
    header->set_robot_id(cut.robot);
    header->set_submap_id(cut.id);
    header->set_format(v1::OCTREE_FORMAT_BT);
    header->set_total_bytes(cut.bytes.size());
    *header->mutable_pose() = hint;
    writer->Write(message);
    for (size_t offset = 0; offset < cut.bytes.size(); offset += (1u << 20)) {
      message.Clear();
      message.set_chunk(cut.bytes.substr(offset, 1u << 20));
      writer->Write(message);
    }
    writer->WritesDone();
    const grpc::Status status = writer->Finish();
    EXPECT_TRUE(status.ok()) << cut.id << ": " << status.error_message();
    return response.job_id();
  }

  v1::Job WaitForJob(uint64_t job_id) {
    const auto deadline = std::chrono::steady_clock::now() + kJobWait;
    v1::Job job;
    while (std::chrono::steady_clock::now() < deadline) {
      grpc::ClientContext context;
      v1::GetJobRequest request;
      request.set_job_id(job_id);
      if (stub_->GetJob(&context, request, &job).ok() &&
          (job.state() == v1::JOB_STATE_DONE || job.state() == v1::JOB_STATE_FAILED)) {
        return job;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return job;
  }

  bool WaitNoActiveJobs() {
    const auto deadline = std::chrono::steady_clock::now() + kJobWait;
    while (std::chrono::steady_clock::now() < deadline) {
      grpc::ClientContext context;
      v1::ListJobsRequest request;
      request.set_active_only(true);
      v1::ListJobsResponse response;
      if (stub_->ListJobs(&context, request, &response).ok() && response.jobs_size() == 0) {
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  struct Region {
    grpc::Status status;
    v1::RegionInfo info;
    std::string bytes;
  };
  Region Query(const Box& box_reference, const std::string& reference) {
    v1::QueryRegionRequest request;
    request.mutable_box()->mutable_min()->set_x(box_reference.min.x());
    request.mutable_box()->mutable_min()->set_y(box_reference.min.y());
    request.mutable_box()->mutable_min()->set_z(box_reference.min.z());
    request.mutable_box()->mutable_max()->set_x(box_reference.max.x());
    request.mutable_box()->mutable_max()->set_y(box_reference.max.y());
    request.mutable_box()->mutable_max()->set_z(box_reference.max.z());
    request.set_reference_submap_id(reference);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
    auto reader = stub_->QueryRegion(&context, request);
    Region region;
    v1::QueryRegionResponse message;
    while (reader->Read(&message)) {
      if (message.has_info()) {
        region.info = message.info();
      } else {
        region.bytes += message.chunk();
      }
    }
    region.status = reader->Finish();
    return region;
  }

  std::string ListText() {
    grpc::ClientContext context;
    v1::ListSubmapsResponse response;
    EXPECT_TRUE(stub_->ListSubmaps(&context, v1::ListSubmapsRequest(), &response).ok());
    for (auto& info : *response.mutable_submaps()) info.clear_uploaded_unix_ms();
    return response.DebugString();
  }
  std::string GraphText() { return Graph().DebugString(); }
  v1::GetGraphResponse Graph() {
    grpc::ClientContext context;
    v1::GetGraphResponse response;
    EXPECT_TRUE(stub_->GetGraph(&context, v1::GetGraphRequest(), &response).ok());
    return response;
  }
  // The graph once the optimisation has caught up with every component (bounded poll).
  std::string OptimisedGraphText() {
    for (int poll = 0; poll < 300; ++poll) {
      const v1::GetGraphResponse graph = Graph();
      if (std::all_of(graph.components().begin(), graph.components().end(),
                      [](const v1::Component& c) { return c.poses_optimised(); })) {
        return graph.DebugString();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ADD_FAILURE() << "poses not optimised after 30 s";
    return GraphText();
  }

  // Voxel by voxel over the box (map frame): where the original map is known and the voxel is
  // more than one voxel inside a submap's crop and inside the box, the merged region must have
  // the same occupancy; where the original is unknown, the region must be unknown too.
  void ExpectRegionMatchesOriginal(const octomap::OcTree& region, const Box& box_map,
                                   const Transform& T_reference_map,
                                   const std::vector<const Cut*>& cuts) {
    const double margin = 1.5 * resolution_;
    auto inside = [&](const Box& b, const Eigen::Vector3d& p) {
      return (p.array() > b.min.array() + margin).all() &&
             (p.array() < b.max.array() - margin).all();
    };
    octomap::OcTreeKey lo, hi;
    ASSERT_TRUE(
        original_->coordToKeyChecked(box_map.min.x(), box_map.min.y(), box_map.min.z(), lo));
    ASSERT_TRUE(
        original_->coordToKeyChecked(box_map.max.x(), box_map.max.y(), box_map.max.z(), hi));
    size_t checked_known = 0, occupied = 0, wrong = 0, missing = 0, ghosts = 0;
    for (unsigned kx = lo[0]; kx <= hi[0]; ++kx) {
      for (unsigned ky = lo[1]; ky <= hi[1]; ++ky) {
        for (unsigned kz = lo[2]; kz <= hi[2]; ++kz) {
          const octomap::OcTreeKey key(kx, ky, kz);
          const octomap::point3d c = original_->keyToCoord(key);
          const Eigen::Vector3d c_map(c.x(), c.y(), c.z());
          if (!inside(box_map, c_map)) continue;
          bool covered = false;
          for (const Cut* cut : cuts) covered |= inside(cut->crop_map, c_map);
          if (!covered) continue;
          const Eigen::Vector3d p = T_reference_map * c_map;
          const octomap::OcTreeNode* merged = region.search(p.x(), p.y(), p.z());
          const octomap::OcTreeNode* truth = original_->search(key);
          if (truth == nullptr) {
            ghosts += merged != nullptr;
            continue;
          }
          ++checked_known;
          if (merged == nullptr) {
            ++missing;
            continue;
          }
          const bool truth_occupied = original_->isNodeOccupied(truth);
          occupied += truth_occupied;
          wrong += truth_occupied != region.isNodeOccupied(merged);
        }
      }
    }
    EXPECT_GT(checked_known, 10000u);
    EXPECT_GT(occupied, 1000u);
    EXPECT_EQ(missing, 0u) << "of " << checked_known << " known voxels";
    EXPECT_EQ(wrong, 0u) << "of " << checked_known << " known voxels";
    EXPECT_EQ(ghosts, 0u);
    std::cout << "[ compare  ] " << checked_known << " known voxels checked (" << occupied
              << " occupied): " << missing << " missing, " << wrong << " wrong, " << ghosts
              << " ghosts\n";
  }

  std::string dir_;
  std::string db_;
  std::unique_ptr<octomap::OcTree> original_;
  double resolution_ = 0;
  Box bounds_;
  AtlasdProcess first_, second_;
  std::unique_ptr<v1::AtlasService::Stub> stub_;
};

v1::PoseHint UnknownHint() {
  v1::PoseHint hint;
  hint.mutable_unknown();
  return hint;
}
v1::PoseHint RelativeHint(const std::string& reference, const Transform& T_reference_submap) {
  v1::PoseHint hint;
  hint.mutable_relative()->set_reference_submap_id(reference);
  *hint.mutable_relative()->mutable_t_reference_submap() = MatrixProto(T_reference_submap.matrix());
  return hint;
}
v1::PoseHint OdometryHint(const Transform& T_odom_submap) {
  v1::PoseHint hint;
  *hint.mutable_odometry()->mutable_t_odom_submap() = MatrixProto(T_odom_submap.matrix());
  return hint;
}

TEST_F(AtlasdIntegrationTest, UploadQueryRestartRefuseSecondAndSurviveKill9) {
  // Robot A: three overlapping slabs along x, chained by relative hints.
  const Cut a0 = MakeCut("a0", "robot-a", Slab(0.0, 0.45, 0.0, 1.0), GridPose(1, 10, -5, 0));
  const Cut a1 = MakeCut("a1", "robot-a", Slab(0.3, 0.75, 0.0, 1.0), GridPose(0, 3, 7, 0));
  const Cut a2 = MakeCut("a2", "robot-a", Slab(0.6, 1.0, 0.0, 1.0), GridPose(2, -20, 4, 1));
  // Robot B: two overlapping slabs along y, linked by its own odometry; they overlap robot A's,
  // so the full search joins them to A.
  const Transform T_odom_map = GridPose(3, 7, 7, 0);
  const Cut b0 = MakeCut("b0", "robot-b", Slab(0.0, 1.0, 0.0, 0.6), GridPose(0, -4, 0, 0));
  const Cut b1 = MakeCut("b1", "robot-b", Slab(0.0, 1.0, 0.4, 1.0), GridPose(1, 6, 2, 0));

  Start(&first_, "first");
  std::vector<uint64_t> jobs;
  jobs.push_back(Upload(a0, UnknownHint()));
  jobs.push_back(Upload(a1, RelativeHint("a0", a0.T_map_submap.inverse() * a1.T_map_submap)));
  jobs.push_back(Upload(a2, RelativeHint("a1", a1.T_map_submap.inverse() * a2.T_map_submap)));
  jobs.push_back(Upload(b0, OdometryHint(T_odom_map * b0.T_map_submap)));
  jobs.push_back(Upload(b1, OdometryHint(T_odom_map * b1.T_map_submap)));
  for (uint64_t job : jobs) {
    const v1::Job done = WaitForJob(job);
    ASSERT_EQ(done.state(), v1::JOB_STATE_DONE) << job << " " << done.reason();
  }

  // One component, default reference = anchor of the largest component = a0.
  const Box box_a_map = Box::FromCorners(Eigen::Vector3d(At(0, 0.2), At(1, 0.1), At(2, 0.0)),
                                         Eigen::Vector3d(At(0, 0.8), At(1, 0.9), At(2, 1.0)));
  const Transform T_a0_map = a0.T_map_submap.inverse();
  const Region region_a = Query(alignment::TransformBox(T_a0_map, box_a_map), "");
  ASSERT_TRUE(region_a.status.ok()) << region_a.status.error_message();
  EXPECT_EQ(region_a.info.reference_submap_id(), "a0");
  EXPECT_EQ(region_a.info.component_id(), "a0");
  EXPECT_EQ(region_a.info.submap_ids_size(), 5);
  EXPECT_NEAR(region_a.info.resolution(), resolution_, 1e-9);
  {
    auto tree = alignment::DecodeOctree(region_a.bytes, alignment::OctreeFormat::kBinary);
    ASSERT_TRUE(tree.ok()) << tree.status();
    ExpectRegionMatchesOriginal(**tree, box_a_map, T_a0_map, {&a0, &a1, &a2});
  }
  // The same component in b0's frame.
  const Box box_b_map = Box::FromCorners(Eigen::Vector3d(At(0, 0.3), At(1, 0.2), At(2, 0.0)),
                                         Eigen::Vector3d(At(0, 0.7), At(1, 0.8), At(2, 1.0)));
  const Transform T_b0_map = b0.T_map_submap.inverse();
  const Region region_b = Query(alignment::TransformBox(T_b0_map, box_b_map), "b0");
  ASSERT_TRUE(region_b.status.ok()) << region_b.status.error_message();
  EXPECT_EQ(region_b.info.component_id(), "a0");
  EXPECT_EQ(region_b.info.submap_ids_size(), 5);
  {
    auto tree = alignment::DecodeOctree(region_b.bytes, alignment::OctreeFormat::kBinary);
    ASSERT_TRUE(tree.ok()) << tree.status();
    ExpectRegionMatchesOriginal(**tree, box_b_map, T_b0_map, {&b0, &b1});
  }
  const std::string list_before = ListText();
  const std::string graph_before = OptimisedGraphText();

  // A second atlasd on the same database refuses to start, naming the first one's pid.
  second_ = SpawnAtlasd(ATLASD_PATH, {"--db", db_, "--listen", "127.0.0.1:0"}, dir_ + "/second",
                        std::chrono::seconds(5));
  const std::optional<int> refused =
      second_.pid > 0 ? WaitForExit(second_.pid, kWait) : second_.exit_status;
  second_.pid = -1;
  const std::string second_err = ReadWholeFile(dir_ + "/second.err");
  ASSERT_TRUE(refused.has_value());
  EXPECT_TRUE(WIFEXITED(*refused) && WEXITSTATUS(*refused) != 0);
  EXPECT_NE(second_err.find("database " + db_ + " is in use by another atlasd (pid " +
                            std::to_string(first_.pid) + ")"),
            std::string::npos)
      << second_err;

  // SIGTERM: graceful, exit 0. Restart: the same atlas, the same region bytes.
  const std::optional<int> stopped = StopAtlasd(first_, SIGTERM, kWait);
  ASSERT_TRUE(stopped.has_value());
  EXPECT_TRUE(WIFEXITED(*stopped) && WEXITSTATUS(*stopped) == 0);
  Start(&first_, "restarted");
  EXPECT_EQ(ListText(), list_before);
  EXPECT_EQ(OptimisedGraphText(), graph_before);  // the stored poses, not optimised again
  const Region region_a_again = Query(alignment::TransformBox(T_a0_map, box_a_map), "");
  ASSERT_TRUE(region_a_again.status.ok());
  EXPECT_TRUE(region_a_again.bytes == region_a.bytes);

  // kill -9 right after uploads: whatever their jobs' state, nothing accepted is lost.
  const Cut c0 = MakeCut("c0", "robot-c", Slab(0.1, 0.5, 0.1, 0.5), GridPose(0, 0, 0, 0));
  Upload(c0, UnknownHint());
  StopAtlasd(first_, SIGKILL, kWait);
  // While atlasd is down, leave work exactly as a crash would: a submap stored with its job
  // queued, and a finished job set back to running.
  {
    auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{db_});
    ASSERT_TRUE(db.ok()) << db.status();
    const Cut planted =
        MakeCut("planted", "robot-c", Slab(0.5, 0.9, 0.5, 0.9), GridPose(0, 0, 0, 0));
    auto tree = alignment::DecodeOctree(planted.bytes, alignment::OctreeFormat::kBinary);
    ASSERT_TRUE(tree.ok());
    const alignment::OctreeSummary summary = alignment::Summarize(**tree);
    storage::SubmapRecord record;
    record.submap_id = planted.id;
    record.robot_id = planted.robot;
    record.resolution = summary.resolution;
    record.node_count = summary.node_count;
    record.byte_size = planted.bytes.size();
    record.bounding_box.min = summary.known_bounds.min;
    record.bounding_box.max = summary.known_bounds.max;
    auto inserted = (*db)->InsertSubmapVersion(record, planted.bytes, /*queue_job=*/true);
    ASSERT_TRUE(inserted.ok()) << inserted.status();
    ASSERT_EQ(inserted->job.state, storage::JobState::kQueued);
    ASSERT_TRUE((*db)->UpdateJob(jobs[1], storage::JobState::kRunning, "link", "").ok());
  }
  Start(&first_, "after_kill");
  ASSERT_TRUE(WaitNoActiveJobs());
  {
    grpc::ClientContext context;
    v1::ListJobsResponse all;
    ASSERT_TRUE(stub_->ListJobs(&context, v1::ListJobsRequest(), &all).ok());
    EXPECT_EQ(all.jobs_size(), 7);
    for (const auto& job : all.jobs()) {
      EXPECT_EQ(job.state(), v1::JOB_STATE_DONE) << job.DebugString();
    }
  }
  grpc::ClientContext context;
  v1::ListSubmapsResponse submaps;
  ASSERT_TRUE(stub_->ListSubmaps(&context, v1::ListSubmapsRequest(), &submaps).ok());
  std::map<std::string, uint32_t> versions;
  for (const auto& info : submaps.submaps()) versions[info.submap_id()] = info.version();
  EXPECT_EQ(versions.size(), 7u);
  EXPECT_EQ(versions.count("c0"), 1u);
  EXPECT_EQ(versions.count("planted"), 1u);
  // The requeued relative job linked again: the component still holds robot A's and B's.
  const Region region_a_after = Query(alignment::TransformBox(T_a0_map, box_a_map), "a0");
  ASSERT_TRUE(region_a_after.status.ok());
  const auto& ids = region_a_after.info.submap_ids();
  for (const char* id : {"a0", "a1", "a2", "b0", "b1"}) {
    EXPECT_NE(std::find(ids.begin(), ids.end(), id), ids.end()) << id;
  }
  const std::optional<int> final_stop = StopAtlasd(first_, SIGTERM, kWait);
  ASSERT_TRUE(final_stop.has_value());
  EXPECT_TRUE(WIFEXITED(*final_stop) && WEXITSTATUS(*final_stop) == 0);
}

TEST_F(AtlasdIntegrationTest, InvalidConfigIsRefusedNamingTheKey) {
  const std::string config = dir_ + "/atlasd.yaml";
  {
    std::ofstream out(config);
    out << "listen: 127.0.0.1:0\nqueue_capacity: lots\n";
  }
  AtlasdProcess bad = SpawnAtlasd(ATLASD_PATH, {"--config", config, "--db", db_},
                                  dir_ + "/bad_config", std::chrono::seconds(5));
  if (bad.pid > 0) StopAtlasd(bad, SIGKILL, std::chrono::seconds(5));
  EXPECT_TRUE(bad.address.empty());
  EXPECT_NE(ReadWholeFile(dir_ + "/bad_config.err").find("queue_capacity"), std::string::npos);
}

TEST_F(AtlasdIntegrationTest, SigtermStopsARunningRegionQueryAndExits) {
  const std::string config = dir_ + "/atlasd.yaml";
  {
    std::ofstream out(config);
    // Caps raised so that a long query is allowed to start.
    out << "shutdown_grace_seconds: 1\nregion_max_voxels: 2000000000\n"
        << "region_max_reply_bytes: 4294967296\n";
  }
  Start(&first_, "first", {"--config", config});
  // The whole map, and copies of it turned and shifted about it: a region over all of them
  // resamples every copy, which takes far longer than the shutdown grace.
  const Box everything = Slab(-0.1, 1.1, -0.1, 1.1);
  const Cut base = MakeCut("base", "robot-a", everything, GridPose(0, 0, 0, 0));
  ASSERT_NE(Upload(base, UnknownHint()), 0u);
  for (int i = 1; i <= 12; ++i) {
    const Cut copy =
        MakeCut("copy" + std::to_string(i), "robot-a", everything, GridPose(i % 4, i, -i, 0));
    ASSERT_NE(Upload(copy, RelativeHint("base", copy.T_map_submap)), 0u);
  }
  std::future<Region> query = std::async(std::launch::async, [&] {
    return Query(alignment::TransformBox(Transform::Identity(), everything), "base");
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  const std::optional<int> stopped = StopAtlasd(first_, SIGTERM, std::chrono::seconds(60));
  ASSERT_TRUE(stopped.has_value());
  EXPECT_TRUE(WIFEXITED(*stopped) && WEXITSTATUS(*stopped) == 0);
  EXPECT_FALSE(query.get().status.ok());
  // The server's side of the query was stopped, not run to its end.
  const std::string log = ReadWholeFile(first_.stderr_path);
  EXPECT_NE(log.find("event=region_refused code="), std::string::npos) << log;
  EXPECT_EQ(log.find("event=region reference="), std::string::npos) << log;
  EXPECT_NE(log.find("event=shutdown_done"), std::string::npos) << log;
}

}  // namespace
}  // namespace atlas::integration
