#include "atlas/alignment/octree_transform.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "octree_nodes.h"

namespace atlas::alignment {
namespace {

using internal::KeyBox;

// Least interpolation weight on known source voxels for an output voxel to become known
// (slightly under one half so that ties, e.g. a shift by exactly half a voxel, count as known).
constexpr double kMinKnownWeight = 0.5 - 1e-6;

// Inverse of internal::MortonCode.
int CompactBits(uint64_t v) {
  v &= 0x249249249249ULL;
  v = (v | (v >> 2)) & 0x0c30c30c30c3ULL;
  v = (v | (v >> 4)) & 0x00f00f00f00fULL;
  v = (v | (v >> 8)) & 0x0000ff0000ffULL;
  v = (v | (v >> 16)) & 0xffffULL;
  return static_cast<int>(v);
}
octomap::OcTreeKey UnpackMorton(uint64_t code) {
  return internal::MakeKey(CompactBits(code), CompactBits(code >> 1), CompactBits(code >> 2));
}

// Pure translation by whole voxels at the source resolution: every leaf can be copied at its
// depth (a pruned leaf stays one node when the shift keeps it aligned) without resampling.
bool IsVoxelShift(const Transform& T_dst_src, double src_res, double out_res,
                  std::array<int, 3>* shift) {
  if (std::abs(src_res - out_res) > 1e-9 * src_res) return false;
  if ((T_dst_src.linear() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9) {
    return false;
  }
  for (int a = 0; a < 3; ++a) {
    const double steps = T_dst_src.translation()[a] / src_res;
    const double rounded = std::round(steps);
    if (std::abs(steps - rounded) > 1e-6 || std::abs(rounded) > internal::kMaxKey) return false;
    (*shift)[a] = static_cast<int>(rounded);
  }
  return true;
}

void ShiftLeaves(const octomap::OcTree& src, const KeyBox* src_bbx, const std::array<int, 3>& shift,
                 const KeyBox& dst_keys, octomap::OcTree& out, internal::StopPoller& stop) {
  internal::ForEachLeaf(
      src, src_bbx,
      [&](const octomap::OcTreeNode& node, const std::array<int, 3>& base, int depth) {
        if (stop.Stop()) return;
        const int size = internal::NodeSize(depth);
        KeyBox moved;
        for (int a = 0; a < 3; ++a) {
          moved.min[a] = base[a] + shift[a];
          moved.max[a] = base[a] + size - 1 + shift[a];
        }
        internal::FillKeyBox(out, moved.Intersect(dst_keys), node.getLogOdds());
      });
}

// Thesis 8.6, fast variant: each source leaf, at its full volume, is sampled on a lattice of
// step min(res_src, res_out) / 2 (fine enough that every output voxel whose cube lies inside the
// moved leaf holds a sample, whatever the rotation: a cube of edge r contains a ball of radius
// r / 2 > (r / 2) * sqrt(3) / 2, the covering radius of the lattice), and each output voxel it
// reaches is written once per source leaf. Where leaves of different value reach the same
// voxel the higher log-odds wins: a thin wall moved off the grid must not vanish into the free
// space beside it (obstacles are what the region map is used for).
void FastResample(const octomap::OcTree& src, const KeyBox* src_bbx, const Transform& T_dst_src,
                  const KeyBox& dst_keys, octomap::OcTree& out, internal::StopPoller& stop) {
  const double src_res = src.getResolution();
  const double out_res = out.getResolution();
  const double step = 0.5 * std::min(src_res, out_res);
  const Eigen::Matrix3d rotation = T_dst_src.linear();
  const Eigen::Vector3d translation = T_dst_src.translation();
  std::vector<uint64_t> keys;
  std::vector<internal::MortonVoxel> voxels;
  internal::ForEachLeaf(
      src, src_bbx,
      [&](const octomap::OcTreeNode& node, const std::array<int, 3>& base, int depth) {
        const int size = internal::NodeSize(depth);
        const double edge = size * src_res;
        const int n = std::max(1, static_cast<int>(std::ceil(edge / step - 1e-9)));
        const double h = edge / n;
        const Eigen::Vector3d corner(static_cast<double>(base[0] - internal::kKeyOrigin) * src_res,
                                     static_cast<double>(base[1] - internal::kKeyOrigin) * src_res,
                                     static_cast<double>(base[2] - internal::kKeyOrigin) * src_res);
        const Eigen::Vector3d origin_dst = rotation * corner + translation;
        const Eigen::Vector3d dx = rotation.col(0) * h, dy = rotation.col(1) * h,
                              dz = rotation.col(2) * h;
        const Eigen::Vector3d first = origin_dst + 0.5 * (dx + dy + dz);
        keys.clear();
        for (int iz = 0; iz < n; ++iz) {
          if (stop.Stop(static_cast<size_t>(n) * n)) return;
          for (int iy = 0; iy < n; ++iy) {
            Eigen::Vector3d p = first + iz * dz + iy * dy;
            for (int ix = 0; ix < n; ++ix, p += dx) {
              int k[3];
              bool inside = true;
              for (int a = 0; a < 3; ++a) {
                k[a] = static_cast<int>(std::floor(p[a] / out_res)) + internal::kKeyOrigin;
                inside = inside && k[a] >= dst_keys.min[a] && k[a] <= dst_keys.max[a];
              }
              if (inside) keys.push_back(internal::MortonCode(k[0], k[1], k[2]));
            }
          }
        }
        // Several samples of one leaf share a voxel: de-duplicate per leaf, which keeps the
        // list for the whole tree short.
        std::sort(keys.begin(), keys.end());
        keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
        const float value = node.getLogOdds();
        for (const uint64_t code : keys) voxels.push_back({code, value});
      });
  // One sort of all writes and one top-down build, instead of a root-to-leaf search per voxel
  // (node creation dominated); where leaves overlap the highest log-odds is kept, as before.
  if (stop.stopped()) return;
  internal::SortKeepMax(voxels);
  internal::BuildFromSortedVoxels(out, voxels, &stop);
}

// Thesis 8.6, exact variant (inverse mapping): each output voxel centre is mapped back into the
// source and takes the trilinear interpolation of the log-odds at the 8 surrounding source voxel
// centres; unknown neighbours are left out (weights renormalised over the known ones), and a
// voxel with no known neighbour stays unknown. A voxel whose known neighbours carry less than
// half the weight stays unknown too: renormalising a sliver of known weight would grow every
// surface facing unknown space (the back of each wall) by a voxel; at half the boundary of
// known space moves by at most half a voxel, like the fast method's. Only output voxels that can
// have a known neighbour are visited: those within one source voxel of a moved source leaf.
void ExactResample(const octomap::OcTree& src, const KeyBox* src_bbx, const Transform& T_dst_src,
                   const KeyBox& dst_keys, octomap::OcTree& out, internal::StopPoller& stop) {
  const double src_res = src.getResolution();
  const double out_res = out.getResolution();
  std::vector<uint64_t> candidates;
  internal::ForEachLeaf(
      src, src_bbx, [&](const octomap::OcTreeNode&, const std::array<int, 3>& base, int depth) {
        const int size = internal::NodeSize(depth);
        Box cube = internal::BoxOfKeys(
            src_res, base, {base[0] + size - 1, base[1] + size - 1, base[2] + size - 1});
        cube.min.array() -= src_res;
        cube.max.array() += src_res;
        const KeyBox keys = internal::KeysWithCentreInside(out_res, TransformBox(T_dst_src, cube))
                                .Intersect(dst_keys);
        if (keys.Empty()) return;
        for (int z = keys.min[2]; z <= keys.max[2]; ++z) {
          if (stop.Stop(static_cast<size_t>(keys.max[0] - keys.min[0] + 1) *
                        (keys.max[1] - keys.min[1] + 1))) {
            return;
          }
          for (int y = keys.min[1]; y <= keys.max[1]; ++y) {
            for (int x = keys.min[0]; x <= keys.max[0]; ++x) {
              candidates.push_back(internal::MortonCode(x, y, z));
            }
          }
        }
      });
  if (stop.stopped()) return;
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());

  const Transform T_src_dst = T_dst_src.inverse();
  // Candidates in Morton order give the results in tree order: built in one top-down pass.
  std::vector<internal::MortonVoxel> voxels;
  voxels.reserve(candidates.size());
  for (const uint64_t code : candidates) {
    if (stop.Stop()) return;
    const octomap::OcTreeKey key = UnpackMorton(code);
    const Eigen::Vector3d p_dst(internal::KeyToCoord(out_res, key[0]),
                                internal::KeyToCoord(out_res, key[1]),
                                internal::KeyToCoord(out_res, key[2]));
    const Eigen::Vector3d p_src = T_src_dst * p_dst;
    // Continuous key coordinate: voxel centres sit at integer values.
    int k0[3];
    double frac[3];
    for (int a = 0; a < 3; ++a) {
      const double c = p_src[a] / src_res - 0.5 + internal::kKeyOrigin;
      const double f = std::floor(c);
      k0[a] = static_cast<int>(f);
      frac[a] = c - f;
    }
    double weight_sum = 0.0;
    double value_sum = 0.0;
    for (int corner = 0; corner < 8; ++corner) {
      int k[3];
      double w = 1.0;
      bool valid = true;
      for (int a = 0; a < 3; ++a) {
        const int bit = (corner >> a) & 1;
        k[a] = k0[a] + bit;
        w *= bit ? frac[a] : 1.0 - frac[a];
        valid = valid && k[a] >= 0 && k[a] <= internal::kMaxKey;
      }
      if (!valid || w <= 0.0) continue;
      const octomap::OcTreeNode* node = src.search(internal::MakeKey(k[0], k[1], k[2]));
      if (node == nullptr) continue;
      weight_sum += w;
      value_sum += w * node->getLogOdds();
    }
    if (weight_sum < kMinKnownWeight) continue;
    voxels.push_back({code, static_cast<float>(value_sum / weight_sum)});
  }
  internal::BuildFromSortedVoxels(out, voxels, &stop);
}

}  // namespace

std::unique_ptr<octomap::OcTree> TransformOctree(const octomap::OcTree& src,
                                                 const Transform& T_dst_src,
                                                 const OctreeTransformParams& params) {
  const double src_res = src.getResolution();
  const double out_res = params.resolution > 0.0 ? params.resolution : src_res;
  auto out = std::make_unique<octomap::OcTree>(out_res);
  internal::CopyOccupancyParams(src, *out);
  if (src.getRoot() == nullptr) return out;

  KeyBox dst_keys;  // the whole key range unless cropped
  KeyBox src_bbx;
  const KeyBox* src_bbx_ptr = nullptr;
  if (params.crop_dst != nullptr) {
    dst_keys = internal::KeysWithCentreInside(out_res, *params.crop_dst);
    if (dst_keys.Empty()) return out;
    // Source leaves that can reach a kept output voxel: the crop mapped back into the source,
    // grown by a voxel of either tree for the cube overlap and the interpolation neighbours.
    Box reach = TransformBox(T_dst_src.inverse(), *params.crop_dst);
    reach.min.array() -= src_res + out_res;
    reach.max.array() += src_res + out_res;
    src_bbx = internal::KeysTouching(src_res, reach);
    if (src_bbx.Empty()) return out;
    src_bbx_ptr = &src_bbx;
  }

  internal::StopPoller stop(params.stop_requested);
  std::array<int, 3> shift{0, 0, 0};
  if (IsVoxelShift(T_dst_src, src_res, out_res, &shift)) {
    // Both methods are exact here (interpolation at voxel centres returns the voxel's value).
    ShiftLeaves(src, src_bbx_ptr, shift, dst_keys, *out, stop);
  } else if (params.method == TransformMethod::kFast) {
    FastResample(src, src_bbx_ptr, T_dst_src, dst_keys, *out, stop);
  } else {
    ExactResample(src, src_bbx_ptr, T_dst_src, dst_keys, *out, stop);
  }
  if (stop.stopped()) return nullptr;
  // Inner occupancy and pruning in one pass (what updateInnerOccupancy() + prune() give).
  internal::UpdateInnerAndPrune(*out);
  return out;
}

}  // namespace atlas::alignment
