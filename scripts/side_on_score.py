#!/usr/bin/env python3
"""The side-on check of issue 22 (scripts/side_on_check.sh): its camera and its score.

Usage:
  scripts/side_on_score.py camera --clip PROBE_DIR --out side.yaml
                                  [--distance-mm 4500] [--height-mm 1500] [--enter 0.72]
                                  [--width 640] [--height 480] [--fov 55]
  scripts/side_on_score.py score --run NAME:CLIP_DIR:TRACK_DIR [--run ...] --camera side.yaml
                                 [--diagnostic NAME,...] [--out RESULTS.json] [--command TEXT] [--machine TEXT]

camera: a pinhole (no distortion, no roll) that looks across the walk of a
`llctrack synth` folder (its truth_markers.csv and manifest.json): its centre
--distance-mm from the straight line through the walk's first and last pelvis
positions, --height-mm above the ground, aimed at the point --enter of the way
along that line, 900 mm above the ground. With --enter past one half plus the
image's half-width, the walker starts outside the image and enters it.

score: per run (a synth folder filmed with that camera, and the folder of
`llctrack track --camera auto --init auto` on its video), over the clip's
frames:
  in_view        some of the body is in the image: the image box of the 15
                 truth markers (pinhole projection) overlaps the image;
  whole_in_view  all of it is: that box, grown by 0.1 of its height on every
                 side (the crown above the head marker, the soles below the
                 ankles, the hands and toes beyond the wrists and ankles),
                 lies inside the image;
  marked         the track marks the frame as one without a person: before
                 the --init auto search's frame (no entry in track.json) or
                 person_absent.
Results: mean_silhouette_iou_whole (track.json's silhouette_iou averaged over
the whole_in_view frames, none left out), the same over every tracked frame,
frames_marked, frames_not_in_view, the marked frames the body was not in view
in and those it was whole in, and the auto camera's height and tilt against
the true ones. The acceptance (every run but those --diagnostic names): the run completed (track.json written), every
frame without the body in view is marked, and mean_silhouette_iou_whole >= 0.6.
Prints a table and, with --out, writes the results as JSON (with the commit of
the working tree, the command and the machine), atomically.
"""
import argparse
import csv
import json
import math
import os
import re
import statistics
import sys

from results_io import commit, write_atomic

IOU_NEEDED = 0.6
WHOLE_MARGIN = 0.1  # of the marker box's height, on every side
TARGET_HEIGHT_MM = 900.0  # the camera's aim above the ground


def read_markers(path):
    """{frame: [(x, y, z), ...]} from a truth_markers.csv (world mm)."""
    frames = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            frames.setdefault(int(row["frame"]), []).append(
                (float(row["x_mm"]), float(row["y_mm"]), float(row["z_mm"])))
    return frames


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def normalized(a):
    n = math.sqrt(sum(v * v for v in a))
    return [v / n for v in a]


def matrix_yaml(name, rows, cols, data):
    values = ", ".join(repr(float(v)) for v in data)
    return (f"{name}: !!opencv-matrix\n   rows: {rows}\n   cols: {cols}\n   dt: d\n"
            f"   data: [ {values} ]\n")


def side_camera(args):
    manifest = json.load(open(os.path.join(args.clip, "manifest.json")))
    ground = manifest["scene"]["ground_y_mm"]
    markers = read_markers(os.path.join(args.clip, "truth_markers.csv"))
    first, last = markers[min(markers)][0], markers[max(markers)][0]  # the pelvis
    along = normalized([last[0] - first[0], 0.0, last[2] - first[2]])
    side = [-along[2], 0.0, along[0]]
    target = [first[i] + args.enter * (last[i] - first[i]) for i in range(3)]
    target[1] = ground + TARGET_HEIGHT_MM
    center = [target[0] + args.distance_mm * side[0], ground + args.height_mm,
              target[2] + args.distance_mm * side[2]]
    forward = normalized(sub(target, center))
    right = normalized(cross(forward, [0.0, 1.0, 0.0]))
    down = cross(forward, right)
    rotation = right + down + forward  # rows: cam_from_world
    translation = [-sum(rotation[3 * r + c] * center[c] for c in range(3)) for r in range(3)]
    f = 0.5 * args.width / math.tan(math.radians(args.fov) / 2)
    k = [f, 0, (args.width - 1) / 2, 0, f, (args.height - 1) / 2, 0, 0, 1]
    text = ("%YAML:1.0\n---\nname: \"side\"\n"
            f"image_width: {args.width}\nimage_height: {args.height}\n" +
            matrix_yaml("camera_matrix", 3, 3, k) +
            matrix_yaml("distortion_coefficients", 1, 5, [0] * 5) +
            matrix_yaml("rotation", 3, 3, rotation) + matrix_yaml("translation", 3, 1, translation) +
            matrix_yaml("ground_plane", 1, 4, [0, 1, 0, -ground]))
    write_atomic(args.out, lambda out: out.write(text))
    return 0


def read_camera(path):
    """(width, height, K, R, t, ground y) of a camera.yaml written by `side_camera`."""
    text = open(path).read()

    def data(key):
        match = re.search(key + r": !!opencv-matrix.*?data: \[(.*?)\]", text, re.S)
        if not match:
            raise SystemExit(f"{path}: no {key}")
        return [float(v) for v in match.group(1).split(",")]

    width = int(re.search(r"image_width: (\d+)", text).group(1))
    height = int(re.search(r"image_height: (\d+)", text).group(1))
    return width, height, data("camera_matrix"), data("rotation"), data("translation"), -data(
        "ground_plane")[3]


def project(camera, point):
    _, _, k, r, t, _ = camera
    x, y, z = (sum(r[3 * i + j] * point[j] for j in range(3)) + t[i] for i in range(3))
    if z <= 0:
        return None
    return k[0] * x / z + k[2], k[4] * y / z + k[5]


def visibility(camera, points):
    """(in_view, whole_in_view) of the body whose markers are `points`."""
    width, height = camera[0], camera[1]
    pixels = [project(camera, p) for p in points]
    if any(p is None for p in pixels):
        return False, False
    x0, x1 = min(p[0] for p in pixels), max(p[0] for p in pixels)
    y0, y1 = min(p[1] for p in pixels), max(p[1] for p in pixels)
    in_view = x1 >= 0 and x0 <= width - 1 and y1 >= 0 and y0 <= height - 1
    m = WHOLE_MARGIN * (y1 - y0)
    whole = x0 - m >= 0 and x1 + m <= width - 1 and y0 - m >= 0 and y1 + m <= height - 1
    return in_view, whole


def true_camera_pose(camera):
    """(height of the optical centre above the ground, mm; tilt below level, degrees)."""
    _, _, _, r, t, ground = camera
    center = [-sum(r[3 * i + j] * t[i] for i in range(3)) for j in range(3)]
    forward = r[6:9]
    tilt = math.degrees(math.atan2(-forward[1], math.hypot(forward[0], forward[2])))
    return center[1] - ground, tilt


def mean_or_none(values):
    return statistics.mean(values) if values else None


def score_run(name, clip, folder, camera, acceptance):
    markers = read_markers(os.path.join(clip, "truth_markers.csv"))
    track_path = os.path.join(folder, "track.json")
    completed = os.path.exists(track_path)
    track = json.load(open(track_path)) if completed else {"frames": []}
    tracked = {f["frame"]: f for f in track["frames"]}
    whole_ious, all_ious = [], []
    marked = not_in_view = marked_not_in_view = marked_whole = whole = unmarked_not_in_view = 0
    iou_missing = 0
    for n in sorted(markers):
        in_view, is_whole = visibility(camera, markers[n])
        frame = tracked.get(n)
        is_marked = frame is None or bool(frame.get("person_absent"))
        iou = None if frame is None else frame.get("silhouette_iou")
        marked += is_marked
        not_in_view += not in_view
        whole += is_whole
        marked_not_in_view += is_marked and not in_view
        unmarked_not_in_view += (not is_marked) and not in_view
        marked_whole += is_marked and is_whole
        if frame is not None and iou is not None:
            all_ious.append(iou)
        if is_whole:
            if iou is None:
                iou_missing += 1
                iou = 0.0  # a whole body the track did not overlap counts as no overlap
            whole_ious.append(iou)
    true_height, true_tilt = true_camera_pose(camera)
    estimate = track.get("camera", {})
    result = {
        "run": name,
        "clip": clip,
        "track": folder,
        "completed": completed,
        "frames": len(markers),
        "frames_tracked": len(track["frames"]),
        "frames_before_person": track.get("init_search", {}).get("frames_before_person"),
        "frames_marked": marked,
        "frames_not_in_view": not_in_view,
        "frames_not_in_view_marked": marked_not_in_view,
        "frames_not_in_view_unmarked": unmarked_not_in_view,
        "frames_whole_in_view": whole,
        "frames_whole_in_view_marked": marked_whole,
        "frames_whole_in_view_without_iou": iou_missing,
        "mean_silhouette_iou_whole": mean_or_none(whole_ious),
        "min_silhouette_iou_whole": min(whole_ious) if whole_ious else None,
        "mean_silhouette_iou_tracked": mean_or_none(all_ious),
        "camera_true": {"height_mm": true_height, "tilt_deg": true_tilt},
        "camera_estimate": {k: estimate.get(k) for k in ("height_mm", "tilt_deg", "frames_used")},
    }
    result["acceptance"] = acceptance
    result["passes"] = (completed and unmarked_not_in_view == 0 and whole_ious != [] and
                        result["mean_silhouette_iou_whole"] >= IOU_NEEDED) if acceptance else None
    return result


def score(args):
    camera = read_camera(args.camera)
    runs = []
    for spec in args.run:
        parts = spec.split(":")
        if len(parts) != 3:
            raise SystemExit(f"--run {spec}: expected NAME:CLIP_DIR:TRACK_DIR")
        acceptance = args.diagnostic is None or parts[0] not in args.diagnostic.split(",")
        runs.append(score_run(*parts, camera, acceptance))
    print(f"{'run':>8} {'frames':>6} {'marked':>6} {'not in view':>11} {'whole':>5} "
          f"{'IoU whole':>9} {'IoU all':>7}  pass")
    for r in runs:
        iou = r["mean_silhouette_iou_whole"]
        all_iou = r["mean_silhouette_iou_tracked"]
        print(f"{r['run']:>8} {r['frames']:>6} {r['frames_marked']:>6} "
              f"{r['frames_not_in_view']:>11} {r['frames_whole_in_view']:>5} "
              f"{'-' if iou is None else f'{iou:.3f}':>9} "
              f"{'-' if all_iou is None else f'{all_iou:.3f}':>7}  "
              f"{'diagnostic' if r['passes'] is None else 'yes' if r['passes'] else 'no'}")
    if args.out:
        document = {
            "format": "llctrack.side_on_score",
            "version": 1,
            "criteria": {"mean_silhouette_iou_whole_min": IOU_NEEDED,
                         "whole_margin_of_height": WHOLE_MARGIN,
                         "every_frame_not_in_view_marked": True},
            "commit": commit(),
            "command": args.command,
            "machine": args.machine,
            "runs": runs,
            "all_pass": all(r["passes"] for r in runs if r["acceptance"]),
        }
        write_atomic(args.out, lambda f: (json.dump(document, f, indent=2), f.write("\n")))
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub_parsers = parser.add_subparsers(dest="command_name", required=True)
    cam = sub_parsers.add_parser("camera", help="write the side-on camera")
    cam.add_argument("--clip", required=True, help="a synth folder of the walk")
    cam.add_argument("--out", required=True, help="camera.yaml to write")
    cam.add_argument("--distance-mm", type=float, default=4500.0)
    cam.add_argument("--height-mm", type=float, default=1500.0)
    cam.add_argument("--enter", type=float, default=0.72)
    cam.add_argument("--width", type=int, default=640)
    cam.add_argument("--height", type=int, default=480)
    cam.add_argument("--fov", type=float, default=55.0, help="horizontal, degrees")
    sc = sub_parsers.add_parser("score", help="score side-on tracks")
    sc.add_argument("--run", action="append", required=True, metavar="NAME:CLIP_DIR:TRACK_DIR")
    sc.add_argument("--camera", required=True, help="the camera the clips were filmed with")
    sc.add_argument("--diagnostic", metavar="NAME,...",
                    help="runs that are not the acceptance's own (other flags): no pass/fail")
    sc.add_argument("--out", help="write the results here (JSON)")
    sc.add_argument("--command", default="", help="the command that made the runs")
    sc.add_argument("--machine", default="", help="the machine they ran on")
    args = parser.parse_args()
    return side_camera(args) if args.command_name == "camera" else score(args)


if __name__ == "__main__":
    sys.exit(main())
