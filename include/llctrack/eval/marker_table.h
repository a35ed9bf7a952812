// Marker trajectories as llctrack writes and reads them: truth_markers.csv
// (from `llctrack synth`) and markers.csv (from `llctrack track`).
//
// CSV format (docs/formats/markers.md): a header line `frame,marker,x_mm,y_mm,z_mm`
// then one row per frame per marker, world frame, millimetres, frames in
// increasing order, the same marker names in the same order in every frame.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace llctrack {

struct MarkerTable {
  std::vector<std::string> marker_names;                // M names, in file order
  std::vector<int> frames;                              // F frame numbers
  std::vector<std::vector<Eigen::Vector3d>> positions;  // F x M, world mm

  int NumFrames() const { return static_cast<int>(frames.size()); }
  int NumMarkers() const { return static_cast<int>(marker_names.size()); }
  // Appends one frame; `markers` must have one position per marker name.
  void AddFrame(int frame, const std::vector<Eigen::Vector3d>& markers);
};

// Every coordinate of a marker file lies within this distance of the world
// origin (10 km): anything farther is a broken input or a diverged track.
inline constexpr double kMaxMarkerCoordinateMm = 1e7;

// Throws llctrack::Error "path:line: problem" on a bad header, a bad number,
// a non-finite value or one beyond kMaxMarkerCoordinateMm, frames out of
// order or an inconsistent marker set.
MarkerTable ReadMarkerCsv(const std::string& path);
// Atomic; fixed-point with 3 decimals (micrometres), so output is byte-stable.
// Throws llctrack::Error naming `path`, and writes nothing, when a value is
// not finite or beyond kMaxMarkerCoordinateMm (ReadMarkerCsv would refuse it).
void WriteMarkerCsv(const std::string& path, const MarkerTable& table);
std::string MarkerCsvText(const MarkerTable& table);

}  // namespace llctrack
