// GetStatus's part about the atlasd nodes of a PostgreSQL atlas: this node's id, every
// registered node (alive when its heartbeat is younger than one lease) with the queued and
// running jobs it holds the leases of. Nothing is filled for the only atlasd of an atlas.
//
// Thread safety: free function on values; thread-safe.
#pragma once

#include <cstdint>

#include "atlas/server/coordinator.h"
#include "atlas/v1/atlas.pb.h"

namespace atlas::server {

void FillNodeStatus(const Coordinator::StatusSnapshot& status, int64_t now_unix_ms,
                    v1::GetStatusResponse& response);

}  // namespace atlas::server
