// Test entry point: glog (used by Ceres) initialised once and kept quiet, as
// the CLI does, so that Ceres' informational warnings do not flood the log.
#include <glog/logging.h>
#include <gtest/gtest.h>

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = 2;
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
