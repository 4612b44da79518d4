// Atomic file output: bytes go to a temporary file in the target's directory; commit() fsyncs
// and renames it onto the target, so readers see either the old file or the complete new one,
// and a failed write never leaves a partial output file behind.
#pragma once

#include <filesystem>
#include <string_view>

namespace meshprep::io {

class AtomicFile {
 public:
  // Creates the temporary file next to `target`. Throws Error(Processing) if it cannot.
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();  // removes the temporary file unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Appends bytes. Throws Error(Processing) on a write error (disk full ...).
  void write(std::string_view bytes);
  // Flushes to disk and renames onto the target. Throws Error(Processing) on failure.
  void commit();

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temp_path() const { return temp_; }

 private:
  void fail(const char* what);
  std::filesystem::path target_;
  std::filesystem::path temp_;
  int fd_ = -1;
  bool committed_ = false;
};

// Writes `content` to `path` atomically (AtomicFile + commit).
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

}  // namespace meshprep::io
