// Shared by the libFuzzer targets of tests/fuzz (docs/robustness.md, "Fuzzing"): the input is
// written to a file (the readers' public entry points take a path, as the CLI calls them), and
// every refusal is checked against the house rule for bad input: one line that names the file.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <string_view>

#include "dgkit/common/error.hpp"

#define FUZZ_CHECK(cond)           \
  do {                             \
    if (!(cond)) __builtin_trap(); \
  } while (0)

namespace dgkit::fuzz {

// The input kind: the first byte, '0' + k for kind k (seeds stay readable text). Any byte maps
// to some kind.
inline int Kind(uint8_t first, int kinds) {
  return static_cast<uint8_t>(first - '0') % kinds;
}

// A file of this process holding `bytes` (named `name` in a per-process directory under
// $TMPDIR, else /dev/shm or /tmp); the path is returned. The same name is overwritten each run.
inline std::string WriteTemp(std::string_view name, std::span<const uint8_t> bytes) {
  static const std::string dir = [] {
    const char* t = std::getenv("TMPDIR");
    std::string base = t && *t ? t : (access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
    std::string d = base + "/dgkit-fuzz-" + std::to_string(getpid());
    if (mkdir(d.c_str(), 0700) != 0 && access(d.c_str(), W_OK) != 0) std::abort();
    return d;
  }();
  const std::string path = dir + "/" + std::string(name);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) std::abort();
  std::fclose(f);
  return path;
}

inline std::string WriteTemp(std::string_view name, std::string_view text) {
  return WriteTemp(
      name, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

// A refusal: a message of one line that names the file (its path or its file name).
inline void CheckRefusal(const Status& st, const std::string& path) {
  if (st.ok()) return;
  const std::string& m = st.message();
  // A failing refusal is printed before the trap (the crash report shows what it was).
  const std::string base = path.substr(path.find_last_of('/') + 1);
  if (m.empty() || m.find('\n') != std::string::npos || m.find(base) == std::string::npos)
    std::fprintf(stderr, "refusal breaks the rule (one line naming %s): [%s]\n", base.c_str(),
                 m.c_str());
  FUZZ_CHECK(!m.empty());
  FUZZ_CHECK(m.find('\n') == std::string::npos);
  FUZZ_CHECK(m.find(base) != std::string::npos);
}

template <typename T>
void CheckRefusal(const Result<T>& r, const std::string& path) {
  if (!r.ok()) CheckRefusal(r.status(), path);
}

}  // namespace dgkit::fuzz
