// One private scratch directory for a test program (a model cache, files it writes): made on first
// use, removed when the program's tests end, so every network is compiled once per program and
// nothing is left behind.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace isd::test {

inline std::filesystem::path& scratch_path() {
  static std::filesystem::path p;
  return p;
}

inline const std::filesystem::path& scratch_dir() {
  static const bool made = [] {
    std::string t = (std::filesystem::temp_directory_path() / "isd-test-XXXXXX").string();
    if (::mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    scratch_path() = t;
    return true;
  }();
  (void)made;
  return scratch_path();
}

struct ScratchCleanUp : ::testing::Environment {
  void TearDown() override {
    if (!scratch_path().empty()) std::filesystem::remove_all(scratch_path());
  }
};
inline ::testing::Environment* const kScratchCleanUp = ::testing::AddGlobalTestEnvironment(new ScratchCleanUp);

}  // namespace isd::test
