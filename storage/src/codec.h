// Bit-exact encodings of the values SQLite cannot keep exactly in a REAL column.
//
// Thread safety: stateless functions; safe from any thread.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "atlas/storage/records.h"

namespace atlas::storage::internal {

inline constexpr size_t kEncodedMatrix4dBytes = 16 * sizeof(double);
inline constexpr size_t kEncodedInformation6dBytes = 36 * sizeof(double);

// 16 IEEE-754 doubles, row-major (as in the API's Matrix4), each little-endian, so a database
// file reads the same on any host.
std::string EncodeMatrix4d(const Eigen::Matrix4d& matrix);
// nullopt when `bytes` is not kEncodedMatrix4dBytes long.
std::optional<Eigen::Matrix4d> DecodeMatrix4d(std::string_view bytes);

// The 6x6 information matrix of an edge, encoded as the 4x4 transforms are: 36 doubles,
// row-major, little-endian.
std::string EncodeInformation6d(const Information6d& matrix);
// nullopt when `bytes` is not kEncodedInformation6dBytes long.
std::optional<Information6d> DecodeInformation6d(std::string_view bytes);

// The bit pattern of a double as a signed 64-bit integer (SQLite's INTEGER), and back. Keeps
// -0.0, NaN payloads and denormals, which a REAL column does not.
int64_t DoubleToBits(double value);
double BitsToDouble(int64_t bits);

}  // namespace atlas::storage::internal
