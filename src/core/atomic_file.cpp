#include "treesway/core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include "treesway/core/error.h"

namespace treesway {

namespace fs = std::filesystem;

namespace {
std::atomic<unsigned> g_counter{0};

fs::path parent_dir(const fs::path& target) {
  fs::path dir = target.parent_path();
  return dir.empty() ? fs::path(".") : dir;
}
}  // namespace

void check_writable(const fs::path& target) {
  const fs::path dir = parent_dir(target);
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw RuntimeError("cannot write '" + target.string() + "': directory '" + dir.string() + "' does not exist");
  if (fs::is_directory(target, ec))
    throw RuntimeError("cannot write '" + target.string() + "': it is a directory");
  if (::access(dir.c_str(), W_OK) != 0)
    throw RuntimeError("cannot write '" + target.string() + "': directory '" + dir.string() +
                       "' is not writable (" + std::strerror(errno) + ")");
}

AtomicFile::AtomicFile(const fs::path& target, bool binary) : target_(target) {
  check_writable(target);
  temp_ = parent_dir(target) / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                                std::to_string(g_counter++));
  out_.open(temp_, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
  if (!out_) throw RuntimeError("cannot write '" + target.string() + "': " + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  fs::remove(temp_, ec);
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) throw RuntimeError("writing '" + target_.string() + "' failed (disk full?)");
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  if (ec) throw RuntimeError("cannot rename '" + temp_.string() + "' to '" + target_.string() + "': " + ec.message());
  committed_ = true;
}

void write_file_atomic(const fs::path& target, const std::string& bytes) {
  AtomicFile f(target);
  f.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  f.commit();
}

}  // namespace treesway
