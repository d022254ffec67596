// Translation between the QueryGrid2D messages and the region service's grid query and result:
// the request validated (box, band) into a GridQuery, the result into the info message and the
// row messages that follow it.
//
// Thread safety: free functions; thread-safe.
#pragma once

#include <cstddef>

#include "absl/status/statusor.h"
#include "atlas/server/region_service.h"
#include "atlas/v1/atlas.pb.h"

namespace atlas::server {

// INVALID_ARGUMENT for a missing or invalid box; the band is checked by the region service.
absl::StatusOr<GridQuery> GridQueryFromProto(const v1::QueryGrid2DRequest& request);

v1::GridInfo GridInfoToProto(const GridResult& result);

// How many rows go in one GridRows message so that it stays near `message_bytes`.
int RowsPerMessage(const GridResult& result, const GridQuery& query, size_t message_bytes);

// Rows [first_row, first_row + rows) of the grid, with the layers the query asked for.
v1::GridRows GridRowsToProto(const GridResult& result, const GridQuery& query, int first_row,
                             int rows);

}  // namespace atlas::server
