// dglogd: the onboard logger daemon (docs/dglogd.md). This build offers --check-config; the
// acquisition pipeline and replay land with issue 4.
#include <cstdio>
#include <cstring>
#include <string>

#include "dgkit/firmware/config.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 1;
constexpr int kExitUsage = 2;

void Usage(FILE* to) {
  std::fputs(
      "usage: dglogd --check-config FILE   validate a configuration without touching devices\n"
      "       dglogd --version\n",
      to);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    Usage(stdout);
    return kExitOk;
  }
  if (argc == 2 && std::strcmp(argv[1], "--version") == 0) {
    std::printf("dglogd %s\n", DGKIT_VERSION);
    return kExitOk;
  }
  if (argc == 3 && std::strcmp(argv[1], "--check-config") == 0) {
    auto config = dgkit::firmware::LoadConfig(argv[2]);
    if (!config.ok()) {
      std::fprintf(stderr, "dglogd: %s\n", config.message().c_str());
      return kExitBadInput;
    }
    std::printf("%s: ok\n", argv[2]);
    return kExitOk;
  }
  std::fputs("dglogd: unknown or missing arguments\n", stderr);
  Usage(stderr);
  return kExitUsage;
}
