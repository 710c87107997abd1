// Stage reuse for `autocal run`: a stage is done when its stamp holds the key
// of the same inputs; a changed input file or --fresh redoes it.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "app/stage_cache.h"

namespace autocal::app {
namespace {

namespace fs = std::filesystem;

TEST(Stages, ReusedOnlyWhileTheInputsAreUnchanged) {
  const fs::path dir = fs::temp_directory_path() / ("autocal_stages_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string input = (dir / "log.csv").string();
  std::ofstream(input) << "t\n0\n";
  const std::string key = StageKey({"config text"}, {input});
  EXPECT_EQ(key, StageKey({"config text"}, {input}));
  EXPECT_NE(key, StageKey({"other config"}, {input}));

  const StageCache stages(dir.string(), false);
  EXPECT_FALSE(stages.Done("track", key));
  std::string error;
  ASSERT_TRUE(stages.Finish("track", key, &error)) << error;
  EXPECT_TRUE(stages.Done("track", key));
  EXPECT_FALSE(StageCache(dir.string(), true).Done("track", key));  // --fresh

  std::ofstream(input, std::ios::app) << "1\n";  // the recording changed: another size
  EXPECT_NE(StageKey({"config text"}, {input}), key);
  EXPECT_FALSE(stages.Done("track", StageKey({"config text"}, {input})));
  stages.Forget("track");
  EXPECT_FALSE(stages.Done("track", key));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace autocal::app
