#pragma once
// Where the tests find the shared real data (configured by CMake, TOFNAV_DATA_DIR).

#include <filesystem>
#include <string>

#include <unistd.h>
#include <string>

#include <gtest/gtest.h>

namespace tofnav::test {

inline std::filesystem::path data_dir() {
  return std::filesystem::path(TOFNAV_DATA_DIR);
}

/// Path of a file under shared/data; the test fails (not skips) when the data is missing.
inline std::filesystem::path data_file(const std::string& relative) {
  const auto p = data_dir() / relative;
  EXPECT_TRUE(std::filesystem::exists(p))
      << "missing shared data file " << p << " (configure with -DTOFNAV_DATA_DIR=...)";
  return p;
}

/// A fresh empty folder under the build tree for one test's output.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  // Outside a test (a suite's setup) the process's id keeps the parallel processes of ctest,
  // one per test, out of each other's folders.
  std::string tag = name + "." + std::to_string(::getpid());
  if (info) tag = std::string(info->test_suite_name()) + "." + info->name() + "." + name;
  const auto p = std::filesystem::path(TOFNAV_BINARY_DIR) / "test-scratch" / tag;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace tofnav::test
