// Helpers of the calibration chain tests (calibrate_chain_test, observability_chain_test): a
// whole file as text, and a "key = [a, b, c]" array of dgsim's truth TOML files.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace dgkit::calib_test {

inline std::string Text(const std::string& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The numbers of "key = [a, b, c]" (a line of its own); a failure names a missing key.
inline std::vector<double> Array(const std::string& toml, const std::string& key) {
  std::smatch m;
  const std::regex re("(^|\\n)" + key + " = \\[([^\\]]*)\\]");
  EXPECT_TRUE(std::regex_search(toml, m, re)) << key;
  std::vector<double> v;
  std::stringstream ss(m[2].str());
  for (std::string t; std::getline(ss, t, ',');) v.push_back(std::stod(t));
  return v;
}

}  // namespace dgkit::calib_test
