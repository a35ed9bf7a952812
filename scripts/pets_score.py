#!/usr/bin/env python3
"""Scores `llctrack track` runs on PETS 2009 against the annotated boxes.

Usage:
  scripts/pets_score.py --boxes PETS2009-S2L1.xml --run ID:DIR [--run ID:DIR ...]
                        [--out RESULTS.json] [--frames-out FRAMES.csv]
                        [--command TEXT] [--machine TEXT]

Each --run names the tracked person's object id in the box file and the track
output folder (track.json written with --person-box or --boxes, so its frames
carry pelvis_px; markers.csv for the ankles). Per run, over the tracked frames
in which the person has a box:
  pelvis_in_box   fraction of frames whose projected pelvis (pelvis_px, image
                  pixels) lies inside the person's box (xc +- w/2, yc +- h/2);
  ankle_median_mm median over frames of the lower ankle marker's height above
                  the calibrated ground (track.json's ground.y_mm; world +Y up).
The acceptance (issue 22): pelvis_in_box >= 0.9 and |ankle_median_mm| <= 100.
Frames the box file has no box for (the person out of view) are counted apart.
  follower_in_box fraction of those frames whose followed box (person_box_px) has
                  its centre inside the person's box.
With --frames-out, one CSV row per tracked frame (person, frame, person_present,
pelvis_in_box: 1/0/empty without a box, silhouette_iou: empty when none,
follower_in_box: 1/0/empty, person_found: the follower found the person,
follower_nearest_person: the annotated person whose box centre is nearest the
followed box's centre), for scripts/plot_pets_iou.py.
Prints a table and, with --out, writes the results as JSON (with the commit of
the working tree, the command and the machine), atomically.
"""
import argparse
import csv
import json
import math
import os
import statistics
import sys
import xml.etree.ElementTree as ET

from results_io import commit, write_atomic

PELVIS_IN_BOX_NEEDED = 0.9
ANKLE_MEDIAN_MM_NEEDED = 100.0
ANKLES = ("lankle", "rankle")


def read_all_boxes(path):
    """{frame: {person: (x0, y0, x1, y1)}} of every person in a PETS box file."""
    boxes = {}
    for frame in ET.parse(path).getroot().iter("frame"):
        for obj in frame.iter("object"):
            box = obj.find("box")
            xc, yc = float(box.get("xc")), float(box.get("yc"))
            w, h = float(box.get("w")), float(box.get("h"))
            boxes.setdefault(int(frame.get("number")), {})[int(obj.get("id"))] = (
                xc - w / 2, yc - h / 2, xc + w / 2, yc + h / 2)
    return boxes


def inside(point, box):
    x0, y0, x1, y1 = box
    return x0 <= point[0] <= x1 and y0 <= point[1] <= y1


def nearest_person(point, frame_boxes):
    """The person whose annotated box centre is nearest `point` (pixels)."""
    def distance(item):
        x0, y0, x1, y1 = item[1]
        return math.hypot(point[0] - (x0 + x1) / 2, point[1] - (y0 + y1) / 2)
    return min(frame_boxes.items(), key=distance)[0] if frame_boxes else None


def read_ankles(path):
    """{frame: lower ankle marker's world y, mm} from markers.csv (frame,marker,x_mm,y_mm,z_mm)."""
    lowest = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if row["marker"] in ANKLES:
                frame, y = int(row["frame"]), float(row["y_mm"])
                lowest[frame] = min(y, lowest.get(frame, y))
    return lowest


def score_run(person, folder, boxes_path):
    track = json.load(open(os.path.join(folder, "track.json")))
    if track.get("ground", {}).get("source") != "camera":
        raise SystemExit(f"{folder}/track.json: no calibrated ground (camera ground_plane) was used")
    ground_y = track["ground"]["y_mm"]
    all_boxes = read_all_boxes(boxes_path)
    boxes = {n: b[person] for n, b in all_boxes.items() if person in b}
    ankles = read_ankles(os.path.join(folder, "markers.csv"))
    hits = follower_hits = scored = unboxed = 0
    heights = []
    rows = []
    for frame in track["frames"]:
        n = frame["frame"]
        iou = frame.get("silhouette_iou")
        followed = frame.get("person_box_px")
        centre = None if followed is None else (followed[0] + followed[2] / 2,
                                                 followed[1] + followed[3] / 2)
        row = [person, n, int(bool(frame.get("person_present"))), "",
               "" if iou is None else f"{iou:.4f}", "",
               "" if "person_found" not in frame else int(bool(frame["person_found"])),
               "" if centre is None else nearest_person(centre, all_boxes.get(n, {}))]
        rows.append(row)
        if n not in boxes:
            unboxed += 1
            continue
        scored += 1
        px = frame.get("pelvis_px")
        hit = px is not None and inside(px, boxes[n])
        hits += hit
        row[3] = int(hit)
        if centre is not None:
            follower_hit = inside(centre, boxes[n])
            follower_hits += follower_hit
            row[5] = int(follower_hit)
        heights.append(ankles[n] - ground_y)
    frames = track["frames"]
    result = {
        "person": person,
        "track": folder,
        "first_frame": frames[0]["frame"] if frames else None,
        "last_frame": frames[-1]["frame"] if frames else None,
        "frames": len(frames),
        "frames_scored": scored,
        "frames_without_box": unboxed,
        "frames_person_present": sum(1 for f in frames if f.get("person_present")),
        "pelvis_in_box": hits / scored if scored else None,
        "follower_in_box": follower_hits / scored if scored else None,
        "ankle_median_mm": statistics.median(heights) if heights else None,
        "mean_silhouette_iou": statistics.mean(
            f["silhouette_iou"] for f in frames if f.get("silhouette_iou") is not None)
        if any(f.get("silhouette_iou") is not None for f in frames) else None,
    }
    result["frame_rows"] = rows
    result["passes"] = (result["pelvis_in_box"] is not None and
                        result["pelvis_in_box"] >= PELVIS_IN_BOX_NEEDED and
                        abs(result["ankle_median_mm"]) <= ANKLE_MEDIAN_MM_NEEDED)
    return result


def write_frames(f, rows):
    writer = csv.writer(f, lineterminator="\n")
    writer.writerow(["person", "frame", "person_present", "pelvis_in_box", "silhouette_iou",
                     "follower_in_box", "person_found", "follower_nearest_person"])
    writer.writerows(rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--boxes", required=True, help="the PETS box file (XML)")
    parser.add_argument("--run", action="append", required=True, metavar="ID:DIR",
                        help="person id and its track output folder")
    parser.add_argument("--out", help="write the results here (JSON)")
    parser.add_argument("--frames-out", help="write the per-frame rows here (CSV)")
    parser.add_argument("--command", default="", help="the command that made the runs")
    parser.add_argument("--machine", default="", help="the machine they ran on")
    args = parser.parse_args()
    runs = []
    for spec in args.run:
        person, sep, folder = spec.partition(":")
        if not sep or not person.isdigit():
            raise SystemExit(f"--run {spec}: expected ID:DIR")
        runs.append(score_run(int(person), folder, args.boxes))
    frame_rows = [row for r in runs for row in r.pop("frame_rows")]
    if args.frames_out:
        write_atomic(args.frames_out, lambda f: write_frames(f, frame_rows))
    print(f"{'person':>6} {'frames':>13} {'scored':>6} {'pelvis in box':>13} "
          f"{'ankle median':>12} {'IoU':>5}  pass")
    for r in runs:
        iou = "-" if r["mean_silhouette_iou"] is None else f"{r['mean_silhouette_iou']:.2f}"
        print(f"{r['person']:>6} {r['first_frame']:>6}-{r['last_frame']:<6} {r['frames_scored']:>6} "
              f"{100 * r['pelvis_in_box']:>12.1f}% {r['ankle_median_mm']:>9.1f} mm {iou:>5}  "
              f"{'yes' if r['passes'] else 'no'}")
    if args.out:
        document = {
            "format": "llctrack.pets_score",
            "version": 1,
            "criteria": {"pelvis_in_box_min": PELVIS_IN_BOX_NEEDED,
                         "ankle_median_abs_mm_max": ANKLE_MEDIAN_MM_NEEDED},
            "boxes": os.path.basename(args.boxes),
            "commit": commit(),
            "command": args.command,
            "machine": args.machine,
            "runs": runs,
            "all_pass": all(r["passes"] for r in runs),
        }
        write_atomic(args.out, lambda f: (json.dump(document, f, indent=2), f.write("\n")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
