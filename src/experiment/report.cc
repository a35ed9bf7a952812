// The experiment's reports: results.json, summary.md, error_vs_frame.png.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "llctrack/eval/marker_error.h"
#include "llctrack/experiment/experiment.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/json_io.h"
#include "llctrack/util/plot.h"

namespace llctrack {
namespace fs = std::filesystem;
namespace {

struct MethodSummary {
  MarkerErrorSummary errors;  // every frame of every successful run
  double fps = 0;             // mean over successful runs
  int runs = 0, failed = 0;
  // Frame-weighted over the successful runs with a decomposition.
  int decomposed_frames = 0;
  double pelvis_aligned_mm = 0, along_ray_bias_mm = 0, along_ray_mm = 0;
};

MethodSummary Summarize(const std::vector<const ExperimentRun*>& runs) {
  MethodSummary summary;
  std::vector<double> frames;
  double fps_sum = 0;
  for (const ExperimentRun* run : runs) {
    if (!run->ok) {
      ++summary.failed;
      continue;
    }
    ++summary.runs;
    fps_sum += run->fps;
    frames.insert(frames.end(), run->per_frame_mm.begin(), run->per_frame_mm.end());
    if (run->decomposed) {
      summary.decomposed_frames += run->frames;
      summary.pelvis_aligned_mm += run->frames * run->pelvis_aligned_mm;
      summary.along_ray_bias_mm += run->frames * run->along_ray_bias_mm;
      summary.along_ray_mm += run->frames * run->along_ray_mm;
    }
  }
  if (!frames.empty()) summary.errors = SummarizeErrors(frames);
  if (summary.decomposed_frames > 0) {
    summary.pelvis_aligned_mm /= summary.decomposed_frames;
    summary.along_ray_bias_mm /= summary.decomposed_frames;
    summary.along_ray_mm /= summary.decomposed_frames;
  }
  summary.fps = summary.runs > 0 ? fps_sum / summary.runs : 0.0;
  return summary;
}

// One clip's runs of `method`; every clip's when `clip` is empty.
std::vector<const ExperimentRun*> Select(const ExperimentResults& results, const std::string& clip,
                                         const std::string& method) {
  std::vector<const ExperimentRun*> selected;
  for (const ExperimentRun& run : results.runs) {
    if ((clip.empty() || run.clip == clip) && run.method == method) selected.push_back(&run);
  }
  return selected;
}

// The runs of `method` on clips that are not long walks.
std::vector<const ExperimentRun*> SelectShortClips(const ExperimentResults& results,
                                                   const std::string& method) {
  std::vector<const ExperimentRun*> selected;
  for (const ExperimentRun* run : Select(results, "", method)) {
    if (!IsLongWalkClip(run->clip)) selected.push_back(run);
  }
  return selected;
}

nlohmann::json ResultsJson(const ExperimentResults& results) {
  nlohmann::json runs = nlohmann::json::array();
  for (const ExperimentRun& run : results.runs) runs.push_back(run.ToJson());
  nlohmann::json summary = nlohmann::json::object();
  for (const std::string& method : results.methods) {
    const MethodSummary s = Summarize(Select(results, "", method));
    summary[method] = {{"mean_mm", s.errors.mean_mm},
                       {"median_mm", s.errors.median_mm},
                       {"p90_mm", s.errors.p90_mm},
                       {"frames_over_200mm", s.errors.frames_over_200mm},
                       {"frames", s.errors.frames},
                       {"fps", s.fps},
                       {"runs", s.runs},
                       {"failed", s.failed}};
  }
  nlohmann::json json = {{"runs", runs},
                         {"summary", summary},
                         {"clips", results.clips},
                         {"methods", results.methods},
                         {"protocol", results.protocol}};
  if (!results.command.empty()) json["command"] = results.command;
  if (!results.provenance.empty()) json["provenance"] = results.provenance;
  return json;
}

std::string Fixed(double value, int decimals = 1) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(decimals) << value;
  return out.str();
}

void TableRow(std::ostringstream& md, const std::string& label, const std::string& method,
              const MethodSummary& s) {
  const double over =
      s.errors.frames > 0 ? 100.0 * s.errors.frames_over_200mm / s.errors.frames : 0;
  const bool decomposed = s.decomposed_frames > 0;
  md << "| " << label << " | " << method << " | " << s.runs
     << (s.failed ? " (+" + std::to_string(s.failed) + " failed)" : "") << " | "
     << Fixed(s.errors.mean_mm) << " | " << Fixed(s.errors.median_mm) << " | "
     << Fixed(s.errors.p90_mm) << " | " << Fixed(over) << " | "
     << (decomposed ? Fixed(s.pelvis_aligned_mm) : "-") << " | "
     << (decomposed ? Fixed(s.along_ray_mm) + " (" + (s.along_ray_bias_mm >= 0 ? "+" : "") +
                          Fixed(s.along_ray_bias_mm) + ")"
                    : "-")
     << " | " << Fixed(s.fps) << " |\n";
}

std::string SummaryMarkdown(const ExperimentResults& results) {
  std::ostringstream md;
  md << "# Experiment summary\n\n"
     << "Mean 15-marker 3-D error (mm) of monocular tracks, pooled over every frame of every "
        "camera. \"pose mm\": the same with each frame's pelvis error removed (the pose's own "
        "error); \"depth mm (bias)\": the pelvis's mean absolute (and signed) error along the "
        "camera's viewing ray (+ farther than the truth).";
  const bool any_long = std::any_of(results.clips.begin(), results.clips.end(), IsLongWalkClip);
  md << (any_long ? " The \"all clips\" rows leave out the long walks, which have rows of "
                    "their own.\n\n"
                  : "\n\n")
     << "| clip | method | runs | mean mm | median mm | p90 mm | % frames > 200 mm | pose mm | "
        "depth mm (bias) | frames/s |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& method : results.methods) {
    TableRow(md, any_long ? "**all clips**" : "**all**", method,
             Summarize(SelectShortClips(results, method)));
  }
  for (const std::string& clip : results.clips) {
    for (const std::string& method : results.methods) {
      TableRow(md, clip, method, Summarize(Select(results, clip, method)));
    }
  }
  bool any_failed = false;
  for (const ExperimentRun& run : results.runs) {
    if (run.ok) continue;
    if (!any_failed) md << "\n## Failed runs\n\n";
    any_failed = true;
    md << "- " << run.clip << " / " << run.camera << " / " << run.method << ": " << run.error
       << "\n";
  }
  return md.str();
}

// Per frame, the mean over the clip's successful runs of one method (NaN
// where none has the frame).
Eigen::VectorXd MeanOverCameras(const std::vector<const ExperimentRun*>& runs) {
  size_t length = 0;
  for (const ExperimentRun* run : runs) {
    if (run->ok) length = std::max(length, run->per_frame_mm.size());
  }
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(length), count = Eigen::VectorXd::Zero(length);
  for (const ExperimentRun* run : runs) {
    if (!run->ok) continue;
    for (size_t f = 0; f < run->per_frame_mm.size(); ++f) {
      sum[f] += run->per_frame_mm[f];
      count[f] += 1;
    }
  }
  Eigen::VectorXd mean(length);
  for (size_t f = 0; f < length; ++f) {
    mean[f] = count[f] > 0 ? sum[f] / count[f] : std::numeric_limits<double>::quiet_NaN();
  }
  return mean;
}

void SaveErrorPlot(const ExperimentResults& results, const fs::path& path) {
  const int clips = std::max<int>(1, static_cast<int>(results.clips.size()));
  const int cols = std::min(clips, 3), rows = (clips + cols - 1) / cols;
  plot::Figure figure(rows, cols, 520, 360);
  figure.SetTitle("15-marker error per frame, mean over cameras");
  for (int c = 0; c < static_cast<int>(results.clips.size()); ++c) {
    plot::Axes& axes = figure.panel(c / cols, c % cols);
    axes.SetTitle(results.clips[c]);
    axes.SetXLabel("frame");
    axes.SetYLabel("error (mm)");
    for (size_t m = 0; m < results.methods.size(); ++m) {
      const Eigen::VectorXd error =
          MeanOverCameras(Select(results, results.clips[c], results.methods[m]));
      if (error.size() == 0) continue;
      const Eigen::VectorXd frames = Eigen::VectorXd::LinSpaced(error.size(), 0, error.size() - 1);
      axes.Line(frames, error, plot::PaletteColor(static_cast<int>(m)), results.methods[m]);
    }
  }
  figure.SavePng(path);
}

}  // namespace

void WriteExperimentReports(const ExperimentResults& results, const std::string& out_dir) {
  const fs::path out(out_dir);
  WriteJsonFile((out / "results.json").string(), ResultsJson(results));
  WriteFileAtomically(out / "summary.md", SummaryMarkdown(results));
  SaveErrorPlot(results, out / "error_vs_frame.png");
}

}  // namespace llctrack
