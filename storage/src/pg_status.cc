#include "pg_status.h"

namespace atlas::storage::internal {

absl::StatusCode StatusCodeForSqlState(std::string_view sqlstate) {
  if (sqlstate.size() != 5) return absl::StatusCode::kUnavailable;
  if (sqlstate == "23505") return absl::StatusCode::kAlreadyExists;     // unique_violation
  if (sqlstate == "55P03") return absl::StatusCode::kUnavailable;       // lock_not_available
  if (sqlstate == "57014") return absl::StatusCode::kUnavailable;       // query_canceled
  if (sqlstate == "42501") return absl::StatusCode::kPermissionDenied;  // insufficient_privilege
  if (sqlstate == "XX001" || sqlstate == "XX002") return absl::StatusCode::kDataLoss;
  const std::string_view error_class = sqlstate.substr(0, 2);
  if (error_class == "23") return absl::StatusCode::kFailedPrecondition;  // constraints
  if (error_class == "40") return absl::StatusCode::kAborted;             // serialization, deadlock
  if (error_class == "22") return absl::StatusCode::kInvalidArgument;     // data exceptions
  if (error_class == "53") return absl::StatusCode::kResourceExhausted;   // disk, memory
  if (error_class == "28") return absl::StatusCode::kPermissionDenied;    // authorisation
  if (error_class == "08" || error_class == "57") return absl::StatusCode::kUnavailable;
  return absl::StatusCode::kInternal;
}

}  // namespace atlas::storage::internal
