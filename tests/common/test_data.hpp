// Where the tests find real data and the built binaries.
//
//   SG_DATA_DIR   folder with the shared real data (default: ../shared/data beside the checkout)
//   SG_BIN_DIR    folder of the built executables (default: the build's bin/)
//
// SG_REQUIRE_DATA("oxford-affine/graf") skips the test with a visible message when absent.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace sg::test {

inline std::filesystem::path data_dir() {
  if (const char* e = std::getenv("SG_DATA_DIR"); e && *e) return e;
  return SG_DEFAULT_DATA_DIR;
}

inline std::filesystem::path data_path(const std::string& rel) {
  return data_dir() / rel;
}

inline std::filesystem::path bin_path(const std::string& exe) {
  if (const char* e = std::getenv("SG_BIN_DIR"); e && *e) return std::filesystem::path(e) / exe;
  return std::filesystem::path(SG_BIN_DIR) / exe;
}

inline std::filesystem::path source_path(const std::string& rel) {
  return std::filesystem::path(SG_SOURCE_DIR) / rel;
}

}  // namespace sg::test

#define SG_REQUIRE_DATA(rel)                                                           \
  do {                                                                                 \
    if (!std::filesystem::exists(::sg::test::data_path(rel)))                          \
      GTEST_SKIP() << "SKIPPED: real data not found at " << ::sg::test::data_path(rel) \
                   << " (set SG_DATA_DIR to the shared data folder)";                  \
  } while (0)
