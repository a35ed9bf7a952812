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

}  // namespace llctrack
