// `--json FILE` of every subcommand (docs/cli.md, "JSON output"): FILE receives the
// machine-readable summary; `-` writes it to stdout instead of the text output.
#pragma once

#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dgkit/common/json_text.hpp"

namespace dgkit::cli {

// Adds the option with the common help text.
inline CLI::Option* AddJsonOption(CLI::App* cmd, std::string* path,
                                  const std::string& what = "the summary") {
  return cmd->add_option("--json", *path, "write " + what + " as JSON to FILE (- = stdout)")
      ->type_name("FILE");
}

// The text output goes to stdout unless the JSON does.
inline bool JsonToStdout(const std::string& path) {
  return path == "-";
}

// Writes `j` (indented by `indent`, -1: one line) to `path` (`-`: stdout). On failure prints
// "dgkit CMD: PATH: cannot write" and returns false.
inline bool WriteJsonOutput(const char* cmd, const std::string& path, const nlohmann::json& j,
                            int indent = 2) {
  if (path.empty()) return true;
  if (path == "-") {
    std::cout << JsonText(j, indent) << '\n';
    std::cout.flush();
    return static_cast<bool>(std::cout);
  }
  std::ofstream f(path);
  if (f) f << JsonText(j, indent) << '\n';
  if (!f) {
    std::fprintf(stderr, "dgkit %s: %s: cannot write\n", cmd, path.c_str());
    return false;
  }
  return true;
}

// The same for a summary a library already serialised (`text`, one JSON document); a newline is
// added when it has none.
inline bool WriteJsonText(const char* cmd, const std::string& path, const std::string& text) {
  if (path.empty()) return true;
  const bool newline = text.empty() || text.back() != '\n';
  if (path == "-") {
    std::cout << text << (newline ? "\n" : "");
    std::cout.flush();
    return static_cast<bool>(std::cout);
  }
  std::ofstream f(path, std::ios::binary);
  if (f) f << text << (newline ? "\n" : "");
  if (!f) {
    std::fprintf(stderr, "dgkit %s: %s: cannot write\n", cmd, path.c_str());
    return false;
  }
  return true;
}

}  // namespace dgkit::cli
