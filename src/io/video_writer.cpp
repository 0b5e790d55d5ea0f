#include "treesway/io/video_writer.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "treesway/core/atomic_file.h"
#include "treesway/core/error.h"

extern char** environ;

namespace treesway {

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool is_executable(const std::filesystem::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

std::string tail_of_file(const std::filesystem::path& p, size_t max_chars) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  if (s.size() > max_chars) s = "..." + s.substr(s.size() - max_chars);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

}  // namespace

OutputKind output_kind(const std::string& path, const std::string& flag) {
  const std::string ext = lower_extension(path);
  const bool pattern = path.find('%') != std::string::npos;
  const std::string allowed =
      "allowed: a video (.mp4 .mkv .mov .webm), a .gif, a PNG frame pattern such as frames/%05d.png, or one .png still";
  if (pattern) {
    if (ext != ".png") throw InputError(SourceLocation{"", 0, flag}, "frame pattern '" + path + "' must end in .png; " + allowed);
    // Exactly one integer conversion, so every frame gets its own name.
    const size_t first = path.find('%');
    if (path.find('%', first + 1) != std::string::npos || frame_path(path, 1) == frame_path(path, 2))
      throw InputError(SourceLocation{"", 0, flag}, "frame pattern '" + path + "' needs exactly one %d-style field (e.g. %05d)");
    return OutputKind::PngSequence;
  }
  if (ext == ".png") return OutputKind::Still;
  if (ext == ".gif") return OutputKind::Gif;
  if (ext == ".mp4" || ext == ".mkv" || ext == ".mov" || ext == ".webm") return OutputKind::Video;
  throw InputError(SourceLocation{"", 0, flag}, "cannot tell the output format of '" + path + "'; " + allowed);
}

std::string frame_path(const std::string& pattern, long long index) {
  const size_t p = pattern.find('%');
  size_t q = p + 1;
  while (q < pattern.size() && (std::isdigit(static_cast<unsigned char>(pattern[q])) || pattern[q] == '0')) ++q;
  if (p == std::string::npos || q >= pattern.size() || pattern[q] != 'd') return pattern;
  const std::string width = pattern.substr(p + 1, q - p - 1);
  char buf[64];
  std::snprintf(buf, sizeof buf, ("%" + width + "lld").c_str(), index);
  return pattern.substr(0, p) + buf + pattern.substr(q + 1);
}

std::string find_ffmpeg() {
  if (const char* env = std::getenv("TREESWAY_FFMPEG"); env && *env) {
    const std::string e = env;
    if (e.find('/') != std::string::npos) return is_executable(e) ? e : std::string();
  }
  const char* name_env = std::getenv("TREESWAY_FFMPEG");
  const std::string name = name_env && *name_env ? name_env : "ffmpeg";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const auto candidate = std::filesystem::path(dir.empty() ? "." : dir) / name;
    if (is_executable(candidate)) return candidate.string();
  }
  return {};
}

struct FfmpegWriter::Impl {
  std::filesystem::path target, temp, log;
  int width = 0, height = 0;
  pid_t pid = -1;
  int fd = -1;
  bool finished = false;

  void kill_and_clean() {
    if (fd >= 0) ::close(fd);
    fd = -1;
    if (pid > 0) {
      ::kill(pid, SIGTERM);
      int status = 0;
      ::waitpid(pid, &status, 0);
      pid = -1;
    }
    std::error_code ec;
    std::filesystem::remove(temp, ec);
    std::filesystem::remove(log, ec);
  }
};

FfmpegWriter::FfmpegWriter(const std::filesystem::path& target, int width, int height, double fps, OutputKind kind)
    : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  const std::string ffmpeg = find_ffmpeg();
  if (ffmpeg.empty())
    throw RuntimeError("ffmpeg was not found (searched PATH" +
                       std::string(std::getenv("TREESWAY_FFMPEG") ? " for $TREESWAY_FFMPEG" : "") +
                       "); it is needed to write " + target.string() +
                       ". Install it (Debian: apt-get install ffmpeg) or write PNG frames instead, e.g. "
                       "-o frames/%05d.png, and encode them later");
  check_writable(target);
  m.target = target;
  m.width = width;
  m.height = height;
  const auto dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  const std::string stem = ".treesway-" + target.stem().string() + ".tmp-" + std::to_string(::getpid());
  m.temp = dir / (stem + target.extension().string());  // ffmpeg picks the container by extension
  m.log = dir / (stem + ".log");

  char size[32], rate[32];
  std::snprintf(size, sizeof size, "%dx%d", width, height);
  std::snprintf(rate, sizeof rate, "%.6g", fps);
  std::vector<std::string> args{ffmpeg, "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24",
                                "-s", size, "-r", rate, "-i", "pipe:0"};
  const std::string ext = target.extension().string();
  if (kind == OutputKind::Gif) {
    // A palette made from the frames themselves: GIF has 256 colours per frame.
    args.insert(args.end(), {"-vf", "split[a][b];[a]palettegen=stats_mode=diff[p];[b][p]paletteuse=dither=bayer:bayer_scale=3",
                             "-loop", "0"});
  } else if (ext == ".webm") {
    args.insert(args.end(), {"-c:v", "libvpx-vp9", "-b:v", "0", "-crf", "32", "-pix_fmt", "yuv420p"});
  } else {
    // H.264 in yuv420p plays everywhere; it needs even sides, so pad odd ones by a pixel.
    args.insert(args.end(), {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset", "medium", "-crf", "20",
                             "-pix_fmt", "yuv420p", "-movflags", "+faststart"});
  }
  args.push_back(m.temp.string());

  int pipefd[2];
  if (::pipe(pipefd) != 0) throw RuntimeError(std::string("cannot create a pipe to ffmpeg: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipefd[0], 0);
  posix_spawn_file_actions_addclose(&actions, pipefd[1]);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, m.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int rc = posix_spawn(&m.pid, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipefd[0]);
  if (rc != 0) {
    ::close(pipefd[1]);
    m.pid = -1;
    throw RuntimeError("cannot start " + ffmpeg + ": " + std::strerror(rc) + "; write PNG frames instead (-o frames/%05d.png)");
  }
  m.fd = pipefd[1];
}

FfmpegWriter::~FfmpegWriter() {
  if (impl_ && !impl_->finished) impl_->kill_and_clean();
}

void FfmpegWriter::write(const Image& rgb) {
  auto& m = *impl_;
  TREESWAY_CHECK(rgb.width == m.width && rgb.height == m.height && rgb.channels == 3, "frame size");
  const uint8_t* p = rgb.pixels.data();
  size_t left = rgb.pixels.size();
  while (left > 0) {
    const ssize_t n = ::write(m.fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = tail_of_file(m.log, 600);
      m.kill_and_clean();
      throw RuntimeError("ffmpeg stopped while encoding " + m.target.string() + (why.empty() ? "" : ": " + why));
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
}

void FfmpegWriter::finish() {
  auto& m = *impl_;
  ::close(m.fd);
  m.fd = -1;
  int status = 0;
  while (::waitpid(m.pid, &status, 0) < 0 && errno == EINTR) {
  }
  m.pid = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string why = tail_of_file(m.log, 600);
    m.kill_and_clean();
    throw RuntimeError("ffmpeg failed to encode " + m.target.string() + (why.empty() ? "" : ": " + why));
  }
  std::error_code ec;
  std::filesystem::rename(m.temp, m.target, ec);
  if (ec) {
    m.kill_and_clean();
    throw RuntimeError("cannot rename the finished video onto " + m.target.string() + ": " + ec.message());
  }
  std::filesystem::remove(m.log, ec);
  m.finished = true;
}

}  // namespace treesway
