// Shared by the fuzz targets and the seed writer: small real maps cut from test/data, the atlas
// the region target queries, and the messages the seeds start from.
//
// Thread safety: free functions; thread-compatible.
#pragma once

#include <octomap/OcTree.h>

#include <memory>
#include <string>

#include "atlas/alignment/octree_codec.h"

namespace atlas::fuzz {

// Reads a whole file; aborts with a message when it cannot (fuzz set-up has no way to go on).
std::string ReadFileOrDie(const std::string& path);

// The map at `path` (.bt or .ot, decoded by the server's codec); aborts when it does not decode.
std::unique_ptr<octomap::OcTree> LoadMapOrDie(const std::string& path);

// The part of `tree` inside a cube of `half_size` metres around its first occupied leaf, cut by
// the region builder: a few kilobytes of a real map. Aborts when the tree has no occupied leaf.
std::unique_ptr<octomap::OcTree> CropAroundOccupied(const octomap::OcTree& tree, double half_size);

// The crop encoded as a file of `format`.
std::string CropBytes(const std::string& map_path, double half_size,
                      alignment::OctreeFormat format);

}  // namespace atlas::fuzz
