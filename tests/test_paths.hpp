// Where a test finds the real data (../shared/data), the source tree, this build, the dgsim it
// runs and the emulator of a cross build (tests/CMakeLists.txt).
//
// The values are in one generated source of each build (BUILD/tests/test_paths.cpp, the
// `dgkit_test_paths` library), not in each test's compile flags: an absolute path in a -D flag
// made every test object depend on where the clone is, so a fresh clone compiled all of them
// again instead of taking them from the compiler cache (tools/test.sh sets CCACHE_BASEDIR to the
// clone). Each macro is a std::string: `DGKIT_DATA_DIR + "/gnss/..."`.
#pragma once

#include <string>

namespace dgkit::testing {

extern const char* const kTestDataDir;
extern const char* const kTestSourceDir;
extern const char* const kTestBinaryDir;
extern const char* const kTestDgsim;  // empty: none (a payload-only build without a host dgsim)
extern const char* const kTestTargetEmulator;  // empty: programs run natively

}  // namespace dgkit::testing

#define DGKIT_DATA_DIR (std::string(::dgkit::testing::kTestDataDir))
#define DGKIT_SOURCE_DIR (std::string(::dgkit::testing::kTestSourceDir))
#define DGKIT_BINARY_DIR (std::string(::dgkit::testing::kTestBinaryDir))
#define DGKIT_DGSIM (std::string(::dgkit::testing::kTestDgsim))
#define DGKIT_TARGET_EMULATOR (std::string(::dgkit::testing::kTestTargetEmulator))
