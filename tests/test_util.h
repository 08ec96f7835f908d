#pragma once
// Shared helpers of the test suite: sign-aware quaternion matchers and temporary directories.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

#include "rfu/quat.h"
#include "rfu/units.h"

namespace rfutest {

// Passes when two quaternions are the same rotation (q and -q alike) within `tol_rad`.
inline ::testing::AssertionResult SameRotation(const rfu::Quat& a, const rfu::Quat& b, double tol_rad) {
  const double angle = rfu::AngleBetween(a, b);
  if (angle <= tol_rad) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "rotations differ by " << rfu::RadToDeg(angle) << " deg (tolerance "
                                       << rfu::RadToDeg(tol_rad) << " deg): [" << a.w() << ", " << a.x() << ", "
                                       << a.y() << ", " << a.z() << "] vs [" << b.w() << ", " << b.x() << ", "
                                       << b.y() << ", " << b.z() << "]";
}

inline ::testing::AssertionResult VecNear(const rfu::Vec3& a, const rfu::Vec3& b, double tol) {
  if ((a - b).norm() <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "(" << a.transpose() << ") vs (" << b.transpose() << "), |diff| = "
                                       << (a - b).norm() << " > " << tol;
}

// A fresh directory under the system temp folder, removed when the object goes.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("rfulab_test_" + std::to_string(rd()) + "_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& s) const { return path_ / s; }

 private:
  std::filesystem::path path_;
};

inline rfu::Quat RandomQuat(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return rfu::QuatFromWxyz(n(rng), n(rng), n(rng), n(rng));
}

}  // namespace rfutest
