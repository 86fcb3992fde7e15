// dgsim: buffered CSV output with shortest round-trip number text (std::to_chars), so that the
// same inputs give byte-identical files and every value reads back exactly.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "dgkit/common/error.hpp"

namespace dgsim {

class CsvWriter {
 public:
  CsvWriter() = default;
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  dgkit::Status Open(const std::string& path, std::string_view header);
  CsvWriter& Num(double v);
  CsvWriter& Int(int64_t v);
  CsvWriter& Str(std::string_view s);
  void EndRow();
  dgkit::Status Close();

 private:
  void Sep();
  void Flush();
  std::FILE* f_ = nullptr;
  std::string path_;
  std::string buf_;
  bool first_ = true;
  bool failed_ = false;
};

dgkit::Status WriteTextFile(const std::string& path, std::string_view text);
dgkit::Status WriteBinaryFile(const std::string& path, const void* data, size_t size);

}  // namespace dgsim
