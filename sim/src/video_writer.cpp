#include "remedi/sim/video_writer.hpp"

#include "render_simd.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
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

namespace {

// BT.601 limited range in 15-bit fixed point: Y = 16 + (65.481 R + 128.553 G + 24.966 B) / 255,
// Cb = 128 + (-37.797 R - 74.203 G + 112 B) / 255, Cr = 128 + (112 R - 93.786 G - 18.214 B) / 255
// (ITU-R BT.601 with R, G, B in 0..255), each coefficient times 32768 / 255, rounded so that
// the chroma rows sum to 0 (grey stays neutral). Chroma takes the sum of 2 x 2 pixels: 2 more
// bits of shift. 15 bits keep every coefficient a signed 16-bit number (for pmaddwd).
constexpr std::int32_t kYR = 8415, kYG = 16519, kYB = 3208;
constexpr std::int32_t kUR = -4857, kUG = -9535, kUB = 14392;
constexpr std::int32_t kVR = 14392, kVG = -12052, kVB = -2340;
constexpr std::int32_t kYOffset = (16 << 15) + (1 << 14);   // + 0.5: rounds
constexpr std::int32_t kCOffset = (128 << 17) + (1 << 16);  // + 0.5: rounds

// Columns [begin, end) of two rows (a above b) into their Y rows and one U and V row.
void yuvRowsScalar(const unsigned char* a, const unsigned char* b, std::size_t begin,
                   std::size_t end, unsigned char* ya, unsigned char* yb, unsigned char* u,
                   unsigned char* v) {
  const auto luma = [](const unsigned char* p) {
    return static_cast<unsigned char>((kYR * p[0] + kYG * p[1] + kYB * p[2] + kYOffset) >> 15);
  };
  for (std::size_t x = begin; x < end; x += 2) {
    const unsigned char* p = a + 3 * x;
    const unsigned char* q = b + 3 * x;
    ya[x] = luma(p);
    ya[x + 1] = luma(p + 3);
    yb[x] = luma(q);
    yb[x + 1] = luma(q + 3);
    const std::int32_t sr = p[0] + p[3] + q[0] + q[3];
    const std::int32_t sg = p[1] + p[4] + q[1] + q[4];
    const std::int32_t sb = p[2] + p[5] + q[2] + q[5];
    u[x / 2] = static_cast<unsigned char>((kUR * sr + kUG * sg + kUB * sb + kCOffset) >> 17);
    v[x / 2] = static_cast<unsigned char>((kVR * sr + kVG * sg + kVB * sb + kCOffset) >> 17);
  }
}

#ifdef REMEDI_RGB_SIMD
// The same integer sums 16 columns at a time, bit for bit; returns the first column left.
__attribute__((target("ssse3"))) std::size_t yuvRowsSsse3(const unsigned char* a,
                                                          const unsigned char* b, std::size_t w,
                                                          unsigned char* ya, unsigned char* yb,
                                                          unsigned char* u, unsigned char* v) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i y_rg = _mm_set1_epi32((kYG << 16) | kYR);  // word pairs (R, G)
  const __m128i y_b = _mm_set1_epi32(kYB);                 // word pairs (B, 0)
  const __m128i y_off = _mm_set1_epi32(kYOffset);
  const __m128i u_rg = _mm_set1_epi32(static_cast<std::int32_t>(
      (static_cast<std::uint32_t>(kUG) << 16) | (static_cast<std::uint32_t>(kUR) & 0xffffu)));
  const __m128i u_b = _mm_set1_epi32(kUB);
  const __m128i v_rg = _mm_set1_epi32(static_cast<std::int32_t>(
      (static_cast<std::uint32_t>(kVG) << 16) | (static_cast<std::uint32_t>(kVR) & 0xffffu)));
  const __m128i v_b =
      _mm_set1_epi32(static_cast<std::int32_t>(static_cast<std::uint32_t>(kVB) & 0xffffu));
  const __m128i c_off = _mm_set1_epi32(kCOffset);
  const __m128i ones = _mm_set1_epi16(1);
  // 4 pixels (words r, g, b, 4 each in the low half) -> 4 luma values as int32.
  const auto luma4 = [&](__m128i r16, __m128i g16, __m128i b16, bool high) {
    const __m128i rg = high ? _mm_unpackhi_epi16(r16, g16) : _mm_unpacklo_epi16(r16, g16);
    const __m128i b0 = high ? _mm_unpackhi_epi16(b16, zero) : _mm_unpacklo_epi16(b16, zero);
    return _mm_srai_epi32(
        _mm_add_epi32(_mm_add_epi32(_mm_madd_epi16(rg, y_rg), _mm_madd_epi16(b0, y_b)), y_off), 15);
  };
  // 16 pixels of one row -> 16 luma bytes.
  const auto luma16 = [&](__m128i r, __m128i g, __m128i b8) {
    const __m128i rl = _mm_unpacklo_epi8(r, zero), gl = _mm_unpacklo_epi8(g, zero),
                  bl = _mm_unpacklo_epi8(b8, zero);
    const __m128i rh = _mm_unpackhi_epi8(r, zero), gh = _mm_unpackhi_epi8(g, zero),
                  bh = _mm_unpackhi_epi8(b8, zero);
    const __m128i lo = _mm_packs_epi32(luma4(rl, gl, bl, false), luma4(rl, gl, bl, true));
    const __m128i hi = _mm_packs_epi32(luma4(rh, gh, bh, false), luma4(rh, gh, bh, true));
    return _mm_packus_epi16(lo, hi);
  };
  // 2 x 2 sums of one channel over 16 columns of both rows -> 8 words.
  const auto sums = [&](__m128i top, __m128i bottom) {
    const __m128i lo = _mm_add_epi16(_mm_unpacklo_epi8(top, zero), _mm_unpacklo_epi8(bottom, zero));
    const __m128i hi = _mm_add_epi16(_mm_unpackhi_epi8(top, zero), _mm_unpackhi_epi8(bottom, zero));
    return _mm_packs_epi32(_mm_madd_epi16(lo, ones), _mm_madd_epi16(hi, ones));
  };
  // 8 chroma samples from their sums (words) -> 8 bytes in the low half.
  const auto chroma8 = [&](__m128i sr, __m128i sg, __m128i sb, __m128i c_rg, __m128i c_b) {
    const auto four = [&](bool high) {
      const __m128i rg = high ? _mm_unpackhi_epi16(sr, sg) : _mm_unpacklo_epi16(sr, sg);
      const __m128i b0 = high ? _mm_unpackhi_epi16(sb, zero) : _mm_unpacklo_epi16(sb, zero);
      return _mm_srai_epi32(
          _mm_add_epi32(_mm_add_epi32(_mm_madd_epi16(rg, c_rg), _mm_madd_epi16(b0, c_b)), c_off),
          17);
    };
    const __m128i words = _mm_packs_epi32(four(false), four(true));
    return _mm_packus_epi16(words, words);
  };
  std::size_t x = 0;
  for (; x + 16 <= w; x += 16) {
    __m128i ra, ga, ba, rb, gb, bb;
    simd::deinterleave16(a + 3 * x, ra, ga, ba);
    simd::deinterleave16(b + 3 * x, rb, gb, bb);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(ya + x), luma16(ra, ga, ba));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(yb + x), luma16(rb, gb, bb));
    const __m128i sr = sums(ra, rb), sg = sums(ga, gb), sb = sums(ba, bb);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(u + x / 2), chroma8(sr, sg, sb, u_rg, u_b));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(v + x / 2), chroma8(sr, sg, sb, v_rg, v_b));
  }
  return x;
}
#endif

}  // namespace

void rgbToYuv420p(const unsigned char* rgb, int width, int height, unsigned char* yuv) {
  const std::size_t W = static_cast<std::size_t>(width), H = static_cast<std::size_t>(height);
  unsigned char* y_plane = yuv;
  unsigned char* u_plane = yuv + W * H;
  unsigned char* v_plane = u_plane + (W / 2) * (H / 2);
#ifdef REMEDI_RGB_SIMD
  const bool ssse3 = simd::hasSsse3();
#endif
  for (std::size_t r = 0; r + 1 < H; r += 2) {
    const unsigned char* a = rgb + r * W * 3;  // rows r and r + 1
    const unsigned char* b = a + W * 3;
    unsigned char* ya = y_plane + r * W;
    unsigned char* yb = ya + W;
    unsigned char* u = u_plane + (r / 2) * (W / 2);
    unsigned char* v = v_plane + (r / 2) * (W / 2);
    std::size_t done = 0;
#ifdef REMEDI_RGB_SIMD
    if (ssse3) done = yuvRowsSsse3(a, b, W, ya, yb, u, v);
#endif
    yuvRowsScalar(a, b, done, W, ya, yb, u, v);
  }
}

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
  // Input: raw frames on stdin (RGB, or the planes write() converted), at the nominal rate.
  append({"-f", "rawvideo", "-pix_fmt", options_.convert_here ? "yuv420p" : "rgb24", "-s", size,
          "-r", std::to_string(options_.fps)});
  append({"-i", "pipe:0"});
  // Output: H.264 in 4:2:0, which every player decodes.
  append({"-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-preset", options_.preset});
  append({"-crf", std::to_string(options_.crf)});
  if (!options_.x264_params.empty()) append({"-x264-params", options_.x264_params});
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
  if (options_.convert_here) {
    yuv_.resize(static_cast<std::size_t>(options_.width) *
                static_cast<std::size_t>(options_.height) * 3 / 2);
  }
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
  if (options_.convert_here) {
    rgbToYuv420p(rgb, options_.width, options_.height, yuv_.data());
    rgb = yuv_.data();
    size = yuv_.size();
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
