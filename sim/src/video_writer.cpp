#include "remedi/sim/video_writer.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <initializer_list>

extern char** environ;

namespace remedi::sim {
namespace {

namespace fs = std::filesystem;

std::string errnoText(int err) {
  return std::string(std::strerror(err));
}

bool isExecutableFile(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

constexpr int kNotReaped = -1;  // waitpid failed (SIGCHLD ignored by the process?)

std::string describeStatus(int status) {
  if (status == kNotReaped) return "an unknown status (waitpid failed)";
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    return "signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  }
  return "wait status " + std::to_string(status);
}

// Checks what ffmpeg would only report after it started: a folder that is missing or not
// writable, or an output path that is a folder.
void checkOutputPath(const std::string& path) {
  if (path.empty()) throw VideoError("video output: expected a file path, got an empty one");
  const fs::path out(path);
  const fs::path folder = out.has_parent_path() ? out.parent_path() : fs::path(".");
  std::error_code ec;
  const fs::file_status st = fs::status(folder, ec);
  if (!fs::exists(st)) {
    throw VideoError("video output " + path + ": expected an existing folder " + folder.string() +
                     ", found none");
  }
  if (!fs::is_directory(st)) {
    throw VideoError("video output " + path + ": expected " + folder.string() +
                     " to be a folder, found a file");
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    throw VideoError("video output " + path + ": expected the folder " + folder.string() +
                     " to be writable, found " + errnoText(errno));
  }
  const fs::file_status target = fs::status(out, ec);
  if (fs::is_directory(target)) {
    throw VideoError("video output " + path + ": expected a file path, found a folder");
  }
  if (fs::exists(target) && ::access(out.c_str(), W_OK) != 0) {
    throw VideoError("video output " + path + ": expected a writable file, found " +
                     errnoText(errno));
  }
}

void checkOptions(const VideoOptions& o) {
  if (o.width <= 0 || o.height <= 0 || o.width % 2 != 0 || o.height % 2 != 0) {
    throw VideoError("video size: expected a positive even width and height (yuv420p), got " +
                     std::to_string(o.width) + "x" + std::to_string(o.height));
  }
  if (o.fps <= 0) {
    throw VideoError("video frame rate: expected a positive number of frames per second, got " +
                     std::to_string(o.fps));
  }
  if (o.crf < 0 || o.crf > 51) {
    throw VideoError("video crf: expected 0..51, got " + std::to_string(o.crf));
  }
  if (o.threads < 0) {
    throw VideoError("video threads: expected 0 (automatic) or more, got " +
                     std::to_string(o.threads));
  }
}

// Blocks SIGPIPE in this thread while alive, so that a write to a pipe whose reader died
// fails with EPIPE instead of killing the process; a SIGPIPE raised meanwhile is consumed
// unless one was already pending before (then it belongs to someone else).
class SigpipeGuard {
 public:
  SigpipeGuard() {
    sigemptyset(&pipe_set_);
    sigaddset(&pipe_set_, SIGPIPE);
    sigset_t pending;
    sigpending(&pending);
    was_pending_ = sigismember(&pending, SIGPIPE) == 1;
    pthread_sigmask(SIG_BLOCK, &pipe_set_, &old_);
  }
  ~SigpipeGuard() {
    if (raised_ && !was_pending_) {
      const timespec zero{0, 0};
      while (sigtimedwait(&pipe_set_, nullptr, &zero) < 0 && errno == EINTR) {
      }
    }
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  SigpipeGuard(const SigpipeGuard&) = delete;
  SigpipeGuard& operator=(const SigpipeGuard&) = delete;
  void raised() { raised_ = true; }

 private:
  sigset_t pipe_set_, old_;
  bool was_pending_ = false;
  bool raised_ = false;
};

}  // namespace

std::string findOnPath(const std::string& program) {
  if (program.empty()) return {};
  if (program.find('/') != std::string::npos) return isExecutableFile(program) ? program : "";
  const char* env = std::getenv("PATH");
  const std::string path_list = env ? env : "/bin:/usr/bin";  // execvp's default
  size_t begin = 0;
  while (begin <= path_list.size()) {
    size_t end = path_list.find(':', begin);
    if (end == std::string::npos) end = path_list.size();
    std::string dir = path_list.substr(begin, end - begin);
    if (dir.empty()) dir = ".";  // an empty PATH entry means the current folder
    const std::string candidate = dir + "/" + program;
    if (isExecutableFile(candidate)) return candidate;
    begin = end + 1;
  }
  return {};
}

VideoWriter::VideoWriter(const std::string& path, const VideoOptions& options)
    : path_(path), options_(options) {
  checkOptions(options_);
  const std::string exe = findOnPath(options_.program);
  if (exe.empty()) {
    const char* env = std::getenv("PATH");
    throw VideoError("video: expected the program '" + options_.program + "' on PATH (" +
                     (env ? env : "unset") +
                     "), found none; it encodes the video (Debian: apt-get install ffmpeg)");
  }
  checkOutputPath(path_);

  const std::string size = std::to_string(options_.width) + "x" + std::to_string(options_.height);
  const auto append = [this](std::initializer_list<std::string> args) {
    argv_.insert(argv_.end(), args);
  };
  append({exe, "-hide_banner", "-nostats", "-loglevel", "error", "-y"});
  // Input: raw RGB frames on stdin, at the nominal rate.
  append({"-f", "rawvideo", "-pix_fmt", "rgb24", "-s", size, "-r", std::to_string(options_.fps)});
  append({"-i", "pipe:0"});
  // Output: H.264 in 4:2:0, which every player decodes.
  append({"-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-preset", options_.preset});
  append({"-crf", std::to_string(options_.crf)});
  if (options_.threads > 0) append({"-threads", std::to_string(options_.threads)});
  // "file:" keeps ffmpeg from reading a path with ':' as a protocol or one starting with '-'
  // as an option; -f mp4 keeps the container independent of the extension.
  append({"-movflags", "+faststart", "-f", "mp4", "file:" + path_});

  // ffmpeg's stderr: a temporary file, unlinked at once so nothing is left behind.
  std::string tmpl = (fs::temp_directory_path() / "remedi_ffmpeg_XXXXXX").string();
  stderr_fd_ = ::mkostemp(tmpl.data(), O_CLOEXEC);
  if (stderr_fd_ < 0) {
    throw VideoError("video: expected to create a temporary file " + tmpl + " for ffmpeg's " +
                     "messages, found " + errnoText(errno));
  }
  ::unlink(tmpl.c_str());

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    const int err = errno;
    ::close(stderr_fd_);
    stderr_fd_ = -1;
    throw VideoError("video: cannot create a pipe to ffmpeg: " + errnoText(err));
  }
  // A larger pipe (1 MiB, the unprivileged maximum) lets us run ahead of the encoder; the
  // default 64 KiB is kept when this is refused.
  (void)::fcntl(fds[1], F_SETPIPE_SZ, 1 << 20);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, stderr_fd_, STDERR_FILENO);
  // ffmpeg gets default signal handling whatever this process does with SIGPIPE.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, pipe_only;
  sigemptyset(&none);
  sigemptyset(&pipe_only);
  sigaddset(&pipe_only, SIGPIPE);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &pipe_only);
  // Its own process group: a Ctrl-C at the terminal (SIGINT to the foreground group) goes
  // to this process alone, which ends the stream so that ffmpeg finishes the MP4, instead
  // of killing the encoder mid-file while the run goes on.
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETPGROUP);

  std::vector<char*> args;
  args.reserve(argv_.size() + 1);
  for (std::string& a : argv_) args.push_back(a.data());
  args.push_back(nullptr);
  const int err = ::posix_spawn(&pid_, exe.c_str(), &actions, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(fds[0]);
  if (err != 0) {
    pid_ = -1;
    ::close(fds[1]);
    ::close(stderr_fd_);
    stderr_fd_ = -1;
    throw VideoError("video: expected to start " + exe + ", found " + errnoText(err));
  }
  pipe_fd_ = fds[1];
}

VideoWriter::~VideoWriter() {
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "remedi: %s\n", e.what());
  }
  if (stderr_fd_ >= 0) ::close(stderr_fd_);
}

void VideoWriter::write(const unsigned char* rgb, std::size_t size) {
  if (!isOpen()) {
    throw VideoError("video " + path_ + ": expected an open video, found it closed");
  }
  const std::size_t expected =
      static_cast<std::size_t>(options_.width) * static_cast<std::size_t>(options_.height) * 3;
  if (size != expected) {
    throw VideoError("video " + path_ + ": expected frames of " + std::to_string(expected) +
                     " bytes (" + std::to_string(options_.width) + "x" +
                     std::to_string(options_.height) + " RGB), got " + std::to_string(size));
  }
  int write_errno = 0;
  {
    SigpipeGuard guard;
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::write(pipe_fd_, rgb + done, size - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        write_errno = errno;
        if (write_errno == EPIPE) guard.raised();
        break;
      }
      done += static_cast<std::size_t>(n);
    }
  }
  if (write_errno != 0) {
    failAfterChildDied("expected ffmpeg to accept frame " + std::to_string(frames_ + 1) +
                       ", found the pipe " +
                       (write_errno == EPIPE ? "closed by ffmpeg" : errnoText(write_errno)));
  }
  ++frames_;
}

void VideoWriter::close() {
  if (!isOpen()) return;
  ::close(pipe_fd_);  // end of stream: ffmpeg finishes the file and exits
  pipe_fd_ = -1;
  const int status = reap();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string tail = stderrTail();
    throw VideoError("ffmpeg writing " + path_ + " (" + std::to_string(frames_) +
                     " frames): expected exit status 0, got " + describeStatus(status) +
                     (tail.empty() ? std::string(", no message") : "; ffmpeg said:\n" + tail));
  }
}

void VideoWriter::failAfterChildDied(const std::string& what) {
  ::close(pipe_fd_);
  pipe_fd_ = -1;
  const int status = reap();
  const std::string tail = stderrTail();
  throw VideoError("ffmpeg writing " + path_ + ": " + what + "; it ended with " +
                   describeStatus(status) +
                   (tail.empty() ? std::string(", no message") : "; ffmpeg said:\n" + tail));
}

int VideoWriter::reap() {
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0) {
    if (errno != EINTR) {
      status = kNotReaped;
      break;
    }
  }
  pid_ = -1;
  return status;
}

std::string VideoWriter::stderrTail() const {
  if (stderr_fd_ < 0) return {};
  constexpr off_t kMaxBytes = 2000;
  constexpr int kMaxLines = 8;
  const off_t end = ::lseek(stderr_fd_, 0, SEEK_END);
  if (end <= 0) return {};
  const off_t begin = end > kMaxBytes ? end - kMaxBytes : 0;
  std::string text(static_cast<size_t>(end - begin), '\0');
  const ssize_t n = ::pread(stderr_fd_, text.data(), text.size(), begin);
  text.resize(n > 0 ? static_cast<size_t>(n) : 0);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  size_t cut = text.size();
  for (int lines = 0; lines < kMaxLines && cut != std::string::npos && cut > 0; ++lines) {
    cut = text.rfind('\n', cut - 1);
  }
  return cut == std::string::npos || cut == 0 ? text : text.substr(cut + 1);
}

std::string VideoWriter::commandLine() const {
  std::string line;
  for (const std::string& a : argv_) {
    if (!line.empty()) line += ' ';
    line += a;
  }
  return line;
}

}  // namespace remedi::sim
