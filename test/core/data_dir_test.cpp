// palace::DataDir(): PALACE_DATA_DIR, else the installed layout, else (in the build tree) the
// source tree's data/. The installed layout is tested on a real, moved install by
// test/CMakeLists.txt's package.relocated_render.
#include "palace/core/data_dir.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

namespace {

namespace fs = std::filesystem;

// Restores PALACE_DATA_DIR as it was before the test.
class DataDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* v = std::getenv("PALACE_DATA_DIR")) m_saved = v;
  }
  void TearDown() override {
    if (m_saved)
      ::setenv("PALACE_DATA_DIR", m_saved->c_str(), 1);
    else
      ::unsetenv("PALACE_DATA_DIR");
  }
  std::optional<std::string> m_saved;
};

TEST_F(DataDirTest, EnvironmentOverrides) {
  const fs::path dir = fs::temp_directory_path();
  ::setenv("PALACE_DATA_DIR", dir.c_str(), 1);
  auto found = palace::DataDir();
  ASSERT_TRUE(found) << found.error().message;
  EXPECT_EQ(*found, dir);
}

TEST_F(DataDirTest, EnvironmentThatIsNoFolderIsAnError) {
  ::setenv("PALACE_DATA_DIR", "/nonexistent/palace-data", 1);
  auto found = palace::DataDir();
  ASSERT_FALSE(found);
  EXPECT_EQ(found.error().code, palace::ErrorCode::kNotFound);
  EXPECT_NE(found.error().message.find("PALACE_DATA_DIR is '/nonexistent/palace-data'"),
            std::string::npos)
      << found.error().message;
}

TEST_F(DataDirTest, EmptyEnvironmentIsUnset) {
  ::setenv("PALACE_DATA_DIR", "", 1);
  auto found = palace::DataDir();
  ASSERT_TRUE(found) << found.error().message;
  EXPECT_TRUE(fs::equivalent(*found, fs::path(PALACE_SOURCE_DIR) / "data"));
}

// This test runs from the build tree, which has no share/palace beside it.
TEST_F(DataDirTest, BuildTreeFindsTheSourceData) {
  ::unsetenv("PALACE_DATA_DIR");
  auto found = palace::DataDir();
  ASSERT_TRUE(found) << found.error().message;
  EXPECT_TRUE(fs::equivalent(*found, fs::path(PALACE_SOURCE_DIR) / "data"));
  EXPECT_TRUE(fs::exists(*found / "worlds" / "parking_lot.yaml"));
}

}  // namespace
