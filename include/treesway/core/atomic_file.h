// Output files are written to a temporary name beside the target and renamed over it only
// when complete, so a failed or interrupted run never leaves a truncated file under the
// requested name (rename within one directory is atomic on POSIX).
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace treesway {

class AtomicFile {
 public:
  /// Opens "<dir>/.<name>.tmp-<pid>-<n>" for writing. Throws RuntimeError when the directory
  /// does not exist or is not writable, naming the path.
  explicit AtomicFile(const std::filesystem::path& target, bool binary = true);
  ~AtomicFile();  ///< removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return out_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  /// Flushes, checks for write errors, closes and renames onto the target.
  void commit();

 private:
  std::filesystem::path target_, temp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Checks up front that `target` can be created (its directory exists and is writable), so a
/// long computation does not run only to fail at the end. Throws RuntimeError naming the path.
void check_writable(const std::filesystem::path& target);

/// Writes `bytes` to `target` atomically.
void write_file_atomic(const std::filesystem::path& target, const std::string& bytes);

}  // namespace treesway
