#pragma once
// Shared helpers of the test suite: sign-aware quaternion matchers, temporary directories and file
// trees.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "rfu/quat.h"
#include "rfu/units.h"

namespace rfutest {

// Passes when two quaternions are the same rotation (q and -q alike) within `tol_rad`.
inline ::testing::AssertionResult SameRotation(const rfu::Quat& a, const rfu::Quat& b,
                                               double tol_rad) {
  const double angle = rfu::AngleBetween(a, b);
  if (angle <= tol_rad) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "rotations differ by " << rfu::RadToDeg(angle) << " deg (tolerance "
         << rfu::RadToDeg(tol_rad) << " deg): [" << a.w() << ", " << a.x() << ", " << a.y() << ", "
         << a.z() << "] vs [" << b.w() << ", " << b.x() << ", " << b.y() << ", " << b.z() << "]";
}

inline ::testing::AssertionResult VecNear(const rfu::Vec3& a, const rfu::Vec3& b, double tol) {
  if ((a - b).norm() <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "(" << a.transpose() << ") vs (" << b.transpose()
                                       << "), |diff| = " << (a - b).norm() << " > " << tol;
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

inline void WriteFile(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  ASSERT_TRUE(out) << path;
  out << bytes;
}

inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// File names in a directory, sorted.
inline std::vector<std::string> Listing(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Every regular file below `dir`, as paths relative to it, sorted.
inline std::vector<std::filesystem::path> Tree(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(std::filesystem::relative(e.path(), dir));
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Passes when both trees hold the same files with the same bytes.
inline ::testing::AssertionResult SameTree(const std::filesystem::path& a,
                                           const std::filesystem::path& b) {
  const auto fa = Tree(a), fb = Tree(b);
  if (fa != fb) {
    auto failure = ::testing::AssertionFailure();
    failure << a << " has " << fa.size() << " files, " << b << " has " << fb.size() << ";";
    std::vector<std::filesystem::path> only;
    std::set_symmetric_difference(fa.begin(), fa.end(), fb.begin(), fb.end(),
                                  std::back_inserter(only));
    for (std::size_t i = 0; i < only.size() && i < 10; ++i)
      failure << " " << only[i] << " in one only";
    return failure;
  }
  for (const auto& f : fa) {
    if (ReadFile(a / f) != ReadFile(b / f)) {
      return ::testing::AssertionFailure() << f << " differs between " << a << " and " << b;
    }
  }
  return ::testing::AssertionSuccess() << fa.size() << " files equal";
}

inline rfu::Quat RandomQuat(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return rfu::QuatFromWxyz(n(rng), n(rng), n(rng), n(rng));
}

}  // namespace rfutest
