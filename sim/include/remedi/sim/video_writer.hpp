// H.264 MP4 output: raw RGB frames piped to an ffmpeg child process. ffmpeg is started
// with an argument vector (never through a shell), so user paths need no quoting; its
// stderr goes to an unlinked temporary file whose last lines end up in error messages. It
// runs in a process group of its own, so that a terminal's Ctrl-C reaches only the caller,
// who then ends the stream (close()) and gets a finished file.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace remedi::sim {

/// Thrown when ffmpeg cannot be found or started, the output cannot be written, or ffmpeg
/// fails; the message names what was expected and what was found.
class VideoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct VideoOptions {
  int width = 1280;                 ///< [px], even (yuv420p halves the chroma planes)
  int height = 720;                 ///< [px], even
  int fps = 30;                     ///< frame rate [1/s]
  int crf = 22;                     ///< x264 constant rate factor [-], 0 (lossless) .. 51
  std::string preset = "veryfast";  ///< x264 speed/size trade-off
  /// More x264 settings (key=value:...; empty: the preset's). Sub-pixel motion refinement 1
  /// instead of veryfast's 2 costs x264 about a quarter of its CPU less (5.6 -> 4.3 ms a 720p
  /// frame on one core), and crf 22 instead of 23 buys back the quality (SSIM 0.9952 against
  /// 0.9951, PSNR 47.2 against 46.5 dB to the frames) for 11 % more bytes.
  std::string x264_params = "subme=1";
  int threads = 0;  ///< x264 threads [-]; 0 lets ffmpeg choose
  /// Where RGB becomes yuv420p: true converts in write() (rgbToYuv420p) and pipes the planes,
  /// half the bytes of RGB, and ffmpeg runs no swscale (about 2 ms of its CPU a 720p frame);
  /// false pipes rgb24 and lets ffmpeg convert. The same colours either way (BT.601, limited
  /// range, as swscale converts RGB to yuv420p).
  bool convert_here = true;
  std::string program = "ffmpeg";  ///< looked up on PATH unless it contains a '/'
};

class VideoWriter {
 public:
  /// Checks the options, ffmpeg's presence and that `path`'s folder exists and is writable,
  /// then starts ffmpeg writing `path` (overwritten if it exists). Throws VideoError.
  VideoWriter(const std::string& path, const VideoOptions& options = {});
  /// Closes (see close()); an error at that point is printed to stderr, not thrown.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends one frame: width * height * 3 bytes of RGB, top row first (Renderer::rgb()).
  /// Throws VideoError on a wrong size, after close(), or when ffmpeg has died (SIGPIPE is
  /// kept from this process; ffmpeg's last stderr lines are in the message).
  void write(const unsigned char* rgb, std::size_t size);
  void write(const std::vector<unsigned char>& rgb) { write(rgb.data(), rgb.size()); }
  /// Ends the stream and waits for ffmpeg. Throws VideoError naming its exit status and its
  /// last stderr lines unless it exited with 0. Calling it again does nothing.
  void close();

  bool isOpen() const { return pid_ > 0; }
  int framesWritten() const { return frames_; }
  const std::string& path() const { return path_; }
  const VideoOptions& options() const { return options_; }
  /// The ffmpeg command line (for logs): argv joined with spaces.
  std::string commandLine() const;

 private:
  [[noreturn]] void failAfterChildDied(const std::string& what);
  int reap();  // waits for ffmpeg, returns its raw wait status
  std::string stderrTail() const;

  std::string path_;
  VideoOptions options_;
  std::vector<std::string> argv_;
  pid_t pid_ = -1;
  int pipe_fd_ = -1;    // our end of ffmpeg's stdin
  int stderr_fd_ = -1;  // ffmpeg's stderr, an unlinked temporary file
  int frames_ = 0;
  std::vector<unsigned char> yuv_;  // the converted frame (convert_here)
};

/// RGB (width * height * 3 bytes, top row first; width and height even) to planar YUV 4:2:0
/// in `yuv` (width * height * 3 / 2 bytes: the Y plane, then U (Cb), then V (Cr), each top row
/// first): BT.601 in limited range (Y 16..235, chroma 16..240), what ffmpeg's swscale makes of
/// rgb24 for yuv420p and what H.264 players assume for an untagged stream; each chroma sample
/// the mean of its 2 x 2 pixels.
void rgbToYuv420p(const unsigned char* rgb, int width, int height, unsigned char* yuv);

/// The path of `program` as execvp would find it on PATH (or `program` itself when it
/// contains a '/' and is executable); empty when there is none.
std::string findOnPath(const std::string& program);

}  // namespace remedi::sim
