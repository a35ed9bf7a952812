#include "llctrack/eval/marker_table.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"

namespace llctrack {

namespace {
constexpr const char* kHeader = "frame,marker,x_mm,y_mm,z_mm";

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

double ParseNumber(const std::string& text, const std::string& path, int line, int column) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size())
    ThrowParseError(path, line, column, "expected a number, got '" + text + "'");
  if (!std::isfinite(value)) ThrowParseError(path, line, column, "non-finite value '" + text + "'");
  if (std::abs(value) > kMaxMarkerCoordinateMm) {
    ThrowParseError(path, line, column,
                    "coordinate " + text + " mm is farther than " +
                        std::to_string(static_cast<long>(kMaxMarkerCoordinateMm)) +
                        " mm from the world origin");
  }
  return value;
}

int ParseFrame(const std::string& text, const std::string& path, int line) {
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || value < 0 || value > 100000000)
    ThrowParseError(path, line, 1, "expected a frame number, got '" + text + "'");
  return static_cast<int>(value);
}

struct PendingFrame {
  int frame = -1;
  std::vector<std::string> names;
  std::vector<Eigen::Vector3d> positions;
};

void FlushFrame(PendingFrame* pending, MarkerTable* table, const std::string& path, int line) {
  if (pending->frame < 0) return;
  if (table->frames.empty()) {
    table->marker_names = pending->names;
  } else if (pending->names != table->marker_names) {
    ThrowParseError(path, line,
                    "frame " + std::to_string(pending->frame) +
                        " does not list the same markers as frame " +
                        std::to_string(table->frames.front()));
  }
  table->frames.push_back(pending->frame);
  table->positions.push_back(pending->positions);
  *pending = PendingFrame();
}
}  // namespace

void MarkerTable::AddFrame(int frame, const std::vector<Eigen::Vector3d>& markers) {
  frames.push_back(frame);
  positions.push_back(markers);
}

MarkerTable ReadMarkerCsv(const std::string& path) {
  std::istringstream in(ReadFileToString(path));
  std::string line;
  int line_number = 0;
  if (!std::getline(in, line))
    ThrowFileError(path, "empty file, expected header '" + std::string(kHeader) + "'");
  ++line_number;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != kHeader)
    ThrowParseError(path, 1, "expected header '" + std::string(kHeader) + "', got '" + line + "'");
  MarkerTable table;
  PendingFrame pending;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> fields = SplitCsvLine(line);
    if (fields.size() != 5)
      ThrowParseError(path, line_number,
                      "expected 5 comma-separated fields, got " + std::to_string(fields.size()));
    const int frame = ParseFrame(fields[0], path, line_number);
    if (frame != pending.frame) {
      if (frame < pending.frame || (!table.frames.empty() && frame <= table.frames.back()))
        ThrowParseError(path, line_number,
                        "frames out of order (frame " + std::to_string(frame) + ")");
      FlushFrame(&pending, &table, path, line_number);
      pending.frame = frame;
    }
    if (fields[1].empty()) ThrowParseError(path, line_number, 2, "empty marker name");
    pending.names.push_back(fields[1]);
    pending.positions.emplace_back(ParseNumber(fields[2], path, line_number, 3),
                                   ParseNumber(fields[3], path, line_number, 4),
                                   ParseNumber(fields[4], path, line_number, 5));
  }
  FlushFrame(&pending, &table, path, line_number);
  if (table.frames.empty()) ThrowFileError(path, "no marker rows");
  return table;
}

std::string MarkerCsvText(const MarkerTable& table) {
  std::string text = std::string(kHeader) + "\n";
  char buffer[256];
  for (int f = 0; f < table.NumFrames(); ++f) {
    LLCTRACK_CHECK(static_cast<int>(table.positions[f].size()) == table.NumMarkers());
    for (int m = 0; m < table.NumMarkers(); ++m) {
      const Eigen::Vector3d& p = table.positions[f][m];
      // Round half away from zero, and print -0 as 0: byte-stable output.
      auto clean = [](double v) {
        v = std::round(v * 1000.0) / 1000.0;
        return v == 0.0 ? 0.0 : v;
      };
      std::snprintf(buffer, sizeof(buffer), "%d,%s,%.3f,%.3f,%.3f\n", table.frames[f],
                    table.marker_names[m].c_str(), clean(p.x()), clean(p.y()), clean(p.z()));
      text += buffer;
    }
  }
  return text;
}

void WriteMarkerCsv(const std::string& path, const MarkerTable& table) {
  // What ReadMarkerCsv would refuse is not written: every file it writes reads.
  for (int f = 0; f < table.NumFrames(); ++f) {
    for (const Eigen::Vector3d& p : table.positions[f]) {
      if (!(p.cwiseAbs().maxCoeff() <= kMaxMarkerCoordinateMm)) {
        ThrowFileError(path, "frame " + std::to_string(table.frames[f]) +
                                 " has a marker farther than " +
                                 std::to_string(static_cast<long>(kMaxMarkerCoordinateMm)) +
                                 " mm from the world origin (or not finite); nothing written");
      }
    }
  }
  WriteFileAtomically(path, MarkerCsvText(table));
}

}  // namespace llctrack
