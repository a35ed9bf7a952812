// Opening a user's video file with a one-line, file-named error.
#pragma once

#include <opencv2/videoio.hpp>
#include <string>

namespace llctrack {

// Opens `path` with OpenCV's FFmpeg backend. Throws llctrack::Error
// "path: problem" for a missing, empty or undecodable file (another format,
// truncated: an MP4 cut short loses its index, so nothing decodes).
// Why not cv::VideoCapture(path) directly: its default backend order tries
// GStreamer first, and both GStreamer and FFmpeg print their own warnings to
// stderr for a bad file, burying the one-line error. This helper asks for
// FFmpeg only and silences FFmpeg's log (OPENCV_FFMPEG_LOGLEVEL, read by
// OpenCV when its FFmpeg backend first initialises; a value the user set is
// kept).
cv::VideoCapture OpenVideo(const std::string& path);

// A video read frame by frame (OpenVideo), held to the frame count its
// container declares: a video that stops decoding before that count
// (truncated, or corrupt mid-way) is an error, not a shorter clip.
class VideoReader {
 public:
  // `hold_to_declared_count` false: the end of what decodes is the end (for
  // readers that only sample the video, such as a learned background).
  explicit VideoReader(const std::string& path, bool hold_to_declared_count = true);

  // The frame count the container declares; 0 when it declares none.
  int declared_frames() const { return declared_frames_; }
  // The container's frame rate in frames/s; 0 when it gives none.
  double fps() const { return fps_; }
  // Frames read so far.
  int frames_read() const { return frames_read_; }

  // Reads the next frame (CV_8UC3, BGR) into `frame`; false at the end.
  // Throws llctrack::Error "path: decoding stopped at frame N (0-based) but
  // the container declares M frames: the video is truncated or corrupt" when
  // the end comes before the declared count (beyond a one-frame tolerance for
  // containers that only estimate their count from the duration). A caller
  // that wants no more than N frames stops after N and never sees the error.
  bool Read(cv::Mat* frame);

 private:
  std::string path_;
  cv::VideoCapture capture_;
  bool hold_to_declared_count_;
  int declared_frames_ = 0;
  double fps_ = 0;
  int frames_read_ = 0;
};

// Silences FFmpeg's own log lines (OPENCV_FFMPEG_LOGLEVEL=-8, AV_LOG_QUIET)
// unless the environment already sets a level: a program reporting its own
// one-line errors for unreadable videos calls it. It changes the process
// environment, so call it once at the start of main, before any thread
// starts and before the first video opens.
void QuietFfmpegLogging();

// Decodes the first `max_frames` frames of `path` (0: all of them) and
// returns how many decoded; throws as VideoReader::Read does when the video
// stops before its declared count. For commands that check a video before
// their work rather than in the middle of it.
int CheckVideoDecodes(const std::string& path, int max_frames = 0);

// The format of `path` ("PNG", "JPEG", "BMP", "TIFF", "WebP", "GIF", "PNM",
// "JPEG 2000", "OpenEXR") when it is a still image: a file with that
// format's signature that decodes to a single frame (FFmpeg reads such a file
// as a video of one frame; a multi-frame GIF or a stream of JPEGs is a
// video). Empty for anything else, a missing file or one FFmpeg cannot
// decode included (OpenVideo reports those).
std::string StillImageFormat(const std::string& path);

}  // namespace llctrack
