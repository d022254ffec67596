// The one place where internal errors (absl::Status) become gRPC status codes; the gRPC
// handlers build no status of their own.
//
// Thread safety: free function; thread-safe.
#pragma once

#include <grpcpp/support/status.h>

#include "absl/status/status.h"

namespace atlas::server {

// Same code (both follow google.rpc.Code), same message. OK maps to OK.
grpc::Status ToGrpcStatus(const absl::Status& status);

}  // namespace atlas::server
