#include "codec.h"

#include <cstring>

namespace atlas::storage::internal {
namespace {

// Row-major, each double's bit pattern little-endian.
template <typename Matrix>
std::string EncodeRowMajor(const Matrix& matrix) {
  std::string bytes(static_cast<size_t>(matrix.size()) * sizeof(double), '\0');
  size_t offset = 0;
  for (int row = 0; row < matrix.rows(); ++row) {
    for (int col = 0; col < matrix.cols(); ++col) {
      const auto bits = static_cast<uint64_t>(DoubleToBits(matrix(row, col)));
      for (int byte = 0; byte < 8; ++byte) {
        bytes[offset++] = static_cast<char>((bits >> (8 * byte)) & 0xffu);
      }
    }
  }
  return bytes;
}

template <typename Matrix>
std::optional<Matrix> DecodeRowMajor(std::string_view bytes) {
  Matrix matrix;
  if (bytes.size() != static_cast<size_t>(matrix.size()) * sizeof(double)) return std::nullopt;
  size_t offset = 0;
  for (int row = 0; row < matrix.rows(); ++row) {
    for (int col = 0; col < matrix.cols(); ++col) {
      uint64_t bits = 0;
      for (int byte = 0; byte < 8; ++byte) {
        bits |= static_cast<uint64_t>(static_cast<unsigned char>(bytes[offset++])) << (8 * byte);
      }
      matrix(row, col) = BitsToDouble(static_cast<int64_t>(bits));
    }
  }
  return matrix;
}

}  // namespace

int64_t DoubleToBits(double value) {
  static_assert(sizeof(double) == sizeof(int64_t), "IEEE-754 binary64 expected");
  int64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  return bits;
}

double BitsToDouble(int64_t bits) {
  double value = 0.0;
  std::memcpy(&value, &bits, sizeof(value));
  return value;
}

std::string EncodeMatrix4d(const Eigen::Matrix4d& matrix) { return EncodeRowMajor(matrix); }

std::optional<Eigen::Matrix4d> DecodeMatrix4d(std::string_view bytes) {
  return DecodeRowMajor<Eigen::Matrix4d>(bytes);
}

std::string EncodeInformation6d(const Information6d& matrix) { return EncodeRowMajor(matrix); }

std::optional<Information6d> DecodeInformation6d(std::string_view bytes) {
  return DecodeRowMajor<Information6d>(bytes);
}

}  // namespace atlas::storage::internal
