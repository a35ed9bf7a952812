// llctrack overlay: the tracked cylinder model drawn over the input video,
// beside a side view of the 3-D pose; optionally a contact sheet PNG.
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "commands.h"
#include "flags.h"
#include "llctrack/body/markers.h"
#include "llctrack/body/subject.h"
#include "llctrack/camera/camera.h"
#include "llctrack/eval/marker_table.h"
#include "llctrack/render/gl_context.h"
#include "llctrack/render/overlay.h"
#include "llctrack/render/overlay_framing.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "llctrack/util/output_guard.h"
#include "llctrack/util/signals.h"
#include "llctrack/util/video_io.h"

namespace llctrack::tools {

namespace {

struct OverlayArgs {
  std::string video, camera, track, subject, out, truth;
  int contact_sheet = 0;
  OverlayCropOptions crop;
};

// Marker positions per frame number, in MarkerId order.
std::map<int, MarkerPositions> MarkersByFrame(const MarkerTable& table, const std::string& path) {
  std::vector<int> column;
  for (const std::string& name : MarkerNames()) {
    const auto it = std::find(table.marker_names.begin(), table.marker_names.end(), name);
    if (it == table.marker_names.end()) ThrowFileError(path, "has no marker '" + name + "'");
    column.push_back(static_cast<int>(it - table.marker_names.begin()));
  }
  std::map<int, MarkerPositions> by_frame;
  for (int f = 0; f < table.NumFrames(); ++f) {
    MarkerPositions markers;
    for (int c : column) markers.push_back(table.positions[f][c]);
    by_frame[table.frames[f]] = markers;
  }
  return by_frame;
}

std::vector<cv::Mat> ReadVideo(const std::string& path, const Camera& camera) {
  if (!std::filesystem::exists(path)) ThrowFileError(path, "no such file");
  VideoReader reader(path);
  std::vector<cv::Mat> frames;
  cv::Mat frame;
  while (reader.Read(&frame)) {
    if (frame.cols != camera.width || frame.rows != camera.height)
      ThrowFileError(path, "frame size " + std::to_string(frame.cols) + "x" +
                               std::to_string(frame.rows) + " differs from the calibration's " +
                               std::to_string(camera.width) + "x" + std::to_string(camera.height));
    frames.push_back(frame.clone());
  }
  if (frames.empty()) ThrowFileError(path, "video has no readable frames");
  return frames;
}

std::string SheetPath(const std::string& out) {
  return std::filesystem::path(out).replace_extension("").string() + "_sheet.png";
}

void WriteVideo(const std::string& path, const std::vector<cv::Mat>& frames, double fps) {
  WriteAtomicallyWith(path, [&](const std::filesystem::path& tmp) {
    cv::VideoWriter writer(tmp.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps,
                           frames.front().size());
    if (!writer.isOpened()) ThrowFileError(path, "no MP4 encoder available to write it");
    for (const cv::Mat& f : frames) writer.write(f);
  });
}

void RunOverlay(const OverlayArgs& args) {
  std::string extension = std::filesystem::path(args.out).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension != ".mp4") throw Error("--out " + args.out + ": must name an .mp4 file");
  OutputGuard guard("overlay", {{"--video", args.video},
                                {"--camera", args.camera},
                                {"--track", args.track},
                                {"--track", std::filesystem::path(args.track) / "markers.csv"},
                                {"--subject", args.subject},
                                {"--truth", args.truth}});
  guard.AddFile("--out", args.out);
  guard.AddFile("--contact-sheet", args.contact_sheet > 0 ? SheetPath(args.out) : "");
  const Camera camera = ReadCameraYaml(args.camera);
  const Subject subject = ReadSubjectJson(args.subject);
  const std::string markers_path = (std::filesystem::path(args.track) / "markers.csv").string();
  const auto estimate = MarkersByFrame(ReadMarkerCsv(markers_path), markers_path);
  std::map<int, MarkerPositions> truth;
  if (!args.truth.empty()) truth = MarkersByFrame(ReadMarkerCsv(args.truth), args.truth);
  if (const std::string format = StillImageFormat(args.video);
      !format.empty() && !(estimate.size() == 1 && estimate.begin()->first == 0)) {
    throw Error("--video " + args.video + ": is a still image (" + format +
                "), not a video; overlay draws a track on the video it was tracked in (a still "
                "only under a track of its one frame, track --frames 1)");
  }
  const std::vector<cv::Mat> frames = ReadVideo(args.video, camera);
  // A track of another (longer) video would be drawn on none, or only some, of its frames.
  if (!estimate.empty() && estimate.rbegin()->first >= static_cast<int>(frames.size())) {
    throw Error("--track " + markers_path + ": tracks frames " +
                std::to_string(estimate.begin()->first) + ".." +
                std::to_string(estimate.rbegin()->first) + ", but " + args.video + " has " +
                std::to_string(frames.size()) + " frames (a track of another video?)");
  }
  double fps = VideoReader(args.video).fps();
  if (!(fps > 0)) fps = 30.0;

  // The crop follows the tracked frames; frames without a track are shown whole.
  std::vector<cv::Rect2d> boxes;
  std::vector<int> tracked;
  for (int f = 0; f < static_cast<int>(frames.size()); ++f) {
    if (const auto est = estimate.find(f); est != estimate.end()) {
      boxes.push_back(PersonBoxInImage(camera, est->second));
      tracked.push_back(f);
    }
  }
  const std::vector<cv::Rect> windows =
      OverlayCropWindows(boxes, {camera.width, camera.height}, args.crop);
  std::map<int, cv::Rect> crop;
  for (size_t i = 0; i < windows.size(); ++i) crop[tracked[i]] = windows[i];
  if (!windows.empty()) {
    std::printf("overlay: the person is small in the frame: showing a %dx%d window around them\n",
                windows.front().width, windows.front().height);
  }

  GlContext context;
  Renderer renderer(context);
  std::vector<cv::Mat> composed;
  for (int f = 0; f < static_cast<int>(frames.size()); ++f) {
    ThrowIfStopRequested();
    const auto est = estimate.find(f);
    const auto tru = truth.find(f);
    if (est == estimate.end()) {  // not tracked (e.g. beyond --frames): frame as it is
      cv::Mat panel(frames[f].rows, frames[f].rows, CV_8UC3, cv::Scalar(245, 245, 245)), both;
      cv::hconcat(frames[f], panel, both);
      composed.push_back(both);
      continue;
    }
    OverlayOptions options;
    if (const auto window = crop.find(f); window != crop.end()) options.crop = window->second;
    cv::Mat image = DrawOverlayFrame(frames[f], camera, renderer, est->second,
                                     tru == truth.end() ? nullptr : &tru->second, subject, options);
    cv::putText(image, "frame " + std::to_string(f), {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                {255, 255, 255}, 1, cv::LINE_AA);
    composed.push_back(image);
    ShowProgress("overlay: frame " + std::to_string(f + 1) + "/" + std::to_string(frames.size()),
                 f + 1 == static_cast<int>(frames.size()));
  }
  EndProgress();
  WriteVideo(args.out, composed, fps);
  std::printf("overlay: wrote %s (%zu frames)\n", args.out.c_str(), composed.size());
  if (args.contact_sheet > 0) {
    if (tracked.empty())
      throw Error("--contact-sheet: " + markers_path + " tracks no frame of the video");
    std::vector<cv::Mat> picks;
    const std::vector<int> sheet_frames = ContactSheetFrames(tracked, args.contact_sheet);
    const int n = static_cast<int>(sheet_frames.size());
    for (int f : sheet_frames) {
      cv::Mat small;
      cv::resize(composed[f], small, {}, 0.5, 0.5, cv::INTER_AREA);
      picks.push_back(small);
    }
    const std::string sheet_path = SheetPath(args.out);
    const cv::Mat sheet = ContactSheet(picks, std::min(n, 4));
    WriteAtomicallyWith(sheet_path, [&](const std::filesystem::path& tmp) {
      if (!cv::imwrite(tmp.string(), sheet)) ThrowFileError(sheet_path, "cannot write PNG");
    });
    std::printf("overlay: wrote %s (%d tracked frames, %d to %d)\n", sheet_path.c_str(), n,
                sheet_frames.front(), sheet_frames.back());
  }
}

}  // namespace

void AddOverlayCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "overlay", "Draw a track's cylinder model and markers over the video (headless, MP4)");
  auto args = std::make_shared<OverlayArgs>();
  cmd->add_option("--video", args->video, "input video")->required();
  cmd->add_option("--camera", args->camera, "its calibration (OpenCV YAML)")->required();
  cmd->add_option("--track", args->track, "track folder holding markers.csv")->required();
  cmd->add_option("--subject", args->subject, "subject.json (cylinder radii)")->required();
  cmd->add_option("--out", args->out, "output MP4")->required();
  cmd->add_option("--truth", args->truth, "truth_markers.csv: drawn in grey in the side view");
  cmd->add_option("--contact-sheet", args->contact_sheet,
                  "also write OUT_sheet.png with N frames spread evenly over the tracked ones")
      ->check(InRange(0, 100));
  cmd->add_option("--crop-below", args->crop.small_fraction,
                  "show a window around the person, scaled up, when their tallest box is under "
                  "this fraction of the frame height (0: never)")
      ->capture_default_str()
      ->check(InRange(0.0, 1.0));
  cmd->callback([args] { RunOverlay(*args); });
}

}  // namespace llctrack::tools
