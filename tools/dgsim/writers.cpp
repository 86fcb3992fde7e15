// dgsim CSV writer.
#include "writers.hpp"

#include <charconv>
#include <cstring>

namespace dgsim {

CsvWriter::~CsvWriter() {
  if (f_) std::fclose(f_);
}

dgkit::Status CsvWriter::Open(const std::string& path, std::string_view header) {
  path_ = path;
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) return dgkit::Status::Error(path + ": cannot write: " + std::strerror(errno));
  buf_.reserve(1 << 20);
  buf_.append(header);
  buf_.push_back('\n');
  return dgkit::Status::Ok();
}

void CsvWriter::Sep() {
  if (!first_) buf_.push_back(',');
  first_ = false;
}

CsvWriter& CsvWriter::Num(double v) {
  Sep();
  char tmp[32];
  auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  buf_.append(tmp, r.ptr);
  return *this;
}

CsvWriter& CsvWriter::Int(int64_t v) {
  Sep();
  char tmp[24];
  auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  buf_.append(tmp, r.ptr);
  return *this;
}

CsvWriter& CsvWriter::Str(std::string_view s) {
  Sep();
  buf_.append(s);
  return *this;
}

void CsvWriter::EndRow() {
  buf_.push_back('\n');
  first_ = true;
  if (buf_.size() > (1u << 20)) Flush();
}

void CsvWriter::Flush() {
  if (!f_ || buf_.empty()) return;
  if (std::fwrite(buf_.data(), 1, buf_.size(), f_) != buf_.size()) failed_ = true;
  buf_.clear();
}

dgkit::Status CsvWriter::Close() {
  Flush();
  if (f_ && std::fclose(f_) != 0) failed_ = true;
  f_ = nullptr;
  if (failed_) return dgkit::Status::Error(path_ + ": write failed");
  return dgkit::Status::Ok();
}

dgkit::Status WriteBinaryFile(const std::string& path, const void* data, size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return dgkit::Status::Error(path + ": cannot write: " + std::strerror(errno));
  const bool ok = std::fwrite(data, 1, size, f) == size;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) return dgkit::Status::Error(path + ": write failed");
  return dgkit::Status::Ok();
}

dgkit::Status WriteTextFile(const std::string& path, std::string_view text) {
  return WriteBinaryFile(path, text.data(), text.size());
}

}  // namespace dgsim
