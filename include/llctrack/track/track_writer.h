// A TrackResult's outputs (docs/formats/track.md): track.json, markers.csv,
// poses.bvh and, when the subject was measured, subject.json. The only place
// the track module makes JSON.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "llctrack/body/body_model.h"
#include "llctrack/eval/marker_table.h"
#include "llctrack/track/track_result.h"

namespace llctrack {

// track.json's document (format "llctrack.track", version 1).
nlohmann::json TrackJson(const TrackResult& result);

// markers.csv's table (eval/marker_table.h): every frame's 15 markers.
MarkerTable TrackMarkers(const TrackResult& result);

// DIR/markers.csv, DIR/poses.bvh (the tracked motion on `body`'s skeleton),
// DIR/track.json and DIR/subject.json (the measured or estimated subject,
// else `body`'s; with an estimate also DIR/skeleton.asf), in a
// StagedDirectory committed at the end (util/atomic_file.h).
void WriteTrackOutputs(const TrackResult& result, const BodyModel& body,
                       const std::string& out_dir);

// DIR/NNNNNN.png (the video's frame number, 6 digits): every frame's kept
// silhouette (FrameResult::silhouette, TrackOptions::keep_silhouettes), in a
// StagedDirectory committed at the end.
void WriteSilhouettes(const TrackResult& result, const std::string& out_dir);

}  // namespace llctrack
