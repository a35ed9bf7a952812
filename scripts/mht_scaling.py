#!/usr/bin/env python3
"""The MHT's speed and accuracy against its modes and seeds per mode (docs/PERFORMANCE.md,
"MHT scaling").

Usage:
  scripts/mht_scaling.py run LLCTRACK WORK [--modes 1,5,10,20] [--seeds 8,16] [--frames N]
                             [--jobs 2] [--results FILE]
  scripts/mht_scaling.py report [--results FILE] [--check]

`run` runs `LLCTRACK experiment --cross-subject --quick --methods mht` once per setting
(--track-args "--mht-modes M --mht-seeds S"), modes in the outer loop, each in WORK/m<M>_s<S>
(rerun to resume; the folds' models are learned and the clips synthesised once, in the first
setting's folder, and copied to the others), and writes, after every setting, the results file (default docs/results/mht_scaling/results.json): per setting the
pooled mean error (mm), the median over the runs of track.json's frames/s (every pass counted),
the mean hypotheses scored per tracked frame and pass, the load average before and after, and
the command, commit and machine.

`report` replaces the block of docs/PERFORMANCE.md between
    <!-- mht scaling: docs/results/mht_scaling/results.json -->
    <!-- end mht scaling -->
with the table made from the results file and writes its plot,
docs/results/mht_scaling/scaling.png (no plotting library): x the frames/s, y the pooled mean
error; one mark per setting, a square of 3, 5, 7 or 9 pixels for 1, 5, 10 or 20 modes (larger
for more), coloured by the seeds per mode (first value blue, second orange, third green), the
marks of one seeds value joined by a line in modes order; grey lines every 5 frames/s and every
10 mm. With --check nothing is written and the exit status is 1 when the block differs.
"""
import argparse
import glob
import json
import os
import re
import shutil
import statistics
import struct
import subprocess
import sys
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join("docs", "results", "mht_scaling", "results.json")
PERFORMANCE = os.path.join(ROOT, "docs", "PERFORMANCE.md")
BLOCK = re.compile(r"(<!-- mht scaling: (?P<path>\S+) -->\n)(?P<body>.*?)(<!-- end mht scaling -->)",
                   re.S)
COLOURS = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40)]


def load_average():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def setting_dir(work, modes, seeds):
    return os.path.join(work, f"m{modes}_s{seeds}")


def share_models(first, folder):
    """Copies the folds' learned models (and what a fold records) and the synthesised clips
    (the same for every setting) from `first`."""
    for fold in glob.glob(os.path.join(first, "folds", "*")):
        target = os.path.join(folder, "folds", os.path.basename(fold))
        os.makedirs(target, exist_ok=True)
        for name in ("model.json", "fold.json", "proportions.asf", "learn.log"):
            source = os.path.join(fold, name)
            if os.path.exists(source) and not os.path.exists(os.path.join(target, name)):
                shutil.copy2(source, target)
        for clips in glob.glob(os.path.join(fold, "seed*", "clips")):
            seed = os.path.basename(os.path.dirname(clips))
            if not os.path.exists(os.path.join(target, seed, "clips")):
                shutil.copytree(clips, os.path.join(target, seed, "clips"))


def hypotheses_per_frame(folder):
    """Mean evaluations over every run's measured frames (the final pass's)."""
    values = []
    for track in glob.glob(os.path.join(folder, "folds", "*", "seed*", "runs", "*", "*", "mht",
                                        "track", "track.json")):
        frames = json.load(open(track))["frames"]
        values += [f["evaluations"] for f in frames if not f.get("initial")]
    return statistics.mean(values) if values else None


def run(args):
    modes = [int(m) for m in args.modes.split(",")]
    seeds = [int(s) for s in args.seeds.split(",")]
    mocap = sorted(glob.glob(os.path.join(ROOT, "assets", "cmu", "amc", "*", "*.amc")))
    settings = []
    first = None
    for m in modes:
        for s in seeds:
            folder = setting_dir(args.work, m, s)
            os.makedirs(folder, exist_ok=True)
            if first:
                share_models(first, folder)
            command = [args.llctrack, "experiment", "--cross-subject", "--quick", "--methods",
                       "mht", "--jobs", str(args.jobs), f"--track-args=--mht-modes {m} --mht-seeds {s}",
                       "--out", folder, "--mocap"] + mocap
            if args.frames:
                command[2:2] = ["--frames", str(args.frames)]
            before = load_average()
            subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
            after = load_average()
            results = json.load(open(os.path.join(folder, "results.json")))
            fps = [r["fps"] for fold in results["folds"] for r in fold["runs"] if r.get("ok")]
            pooled = results["pooled"]["mht"]
            settings.append({"modes": m, "seeds_per_mode": s, "mean_mm": pooled["mean_mm"],
                             "median_mm": pooled["median_mm"], "frames": pooled["frames"],
                             "runs": pooled["runs"], "failed": pooled["failed"],
                             "median_fps": statistics.median(fps),
                             "hypotheses_per_frame": hypotheses_per_frame(folder),
                             "load_average": [before, after]})
            first = first or folder
            print(f"modes {m}, seeds {s}: {pooled['mean_mm']:.1f} mm, "
                  f"{statistics.median(fps):.1f} frames/s (load {before:.1f}-{after:.1f})",
                  flush=True)
            write_results(args, first, settings)


def write_results(args, first, settings):
    """The results file, rewritten after every setting (a stopped run keeps the finished)."""
    results = json.load(open(os.path.join(first, "results.json")))
    out = {"protocol": results["protocol"], "provenance": results.get("provenance", {}),
           "command": "scripts/mht_scaling.py run " + " ".join(sys.argv[2:]),
           "settings": settings}
    out["protocol"].pop("track_args", None)
    path = os.path.join(ROOT, args.results)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path + ".tmp", "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    os.replace(path + ".tmp", path)


def table(results, path):
    p = results["protocol"]
    prov = results.get("provenance", {})
    frames = f"the first {p['frames']} frames of each clip" if p["frames"] else "whole clips"
    lines = [
        f"Cross-subject protocol, the quick development subset ({p['clips_per_person']} clips "
        f"per person, {p['cameras']} cameras, seed {','.join(str(s) for s in p['seeds'])}, "
        f"{frames}), MHT at its defaults but for `--mht-modes` and `--mht-seeds` (samples per "
        f"mode and frame = seeds + 3 search rounds x 8); from `{path}`, made by "
        f"`{results['command']}` at commit {prov.get('commit', '?')[:7]} on "
        f"{prov.get('machine', '?')} ({prov.get('cores', '?')} cores, shared with other "
        "sessions: the load average before and after each setting is given; frames/s is the "
        "median over the runs of track.json's, every pass counted).", "",
        "| modes | seeds per mode | samples per mode | hypotheses per frame | frames/s | "
        "mean error mm | median mm | load average |",
        "|---:|---:|---:|---:|---:|---:|---:|---|"]
    for s in results["settings"]:
        hyp = s["hypotheses_per_frame"]
        lines.append(
            f"| {s['modes']} | {s['seeds_per_mode']} | {s['seeds_per_mode'] + 24} | "
            f"{'-' if hyp is None else f'{hyp:.0f}'} | {s['median_fps']:.1f} | "
            f"{s['mean_mm']:.1f} | {s['median_mm']:.1f} | "
            f"{s['load_average'][0]:.1f}-{s['load_average'][1]:.1f} |")
    return "\n".join(lines) + "\n"


def write_png(path, width, height, pixels):
    raw = b"".join(b"\x00" + bytes(c for px in row for c in px) for row in pixels)

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path + ".tmp", "wb") as f:
        f.write(png)
    os.replace(path + ".tmp", path)


def plot(results, path):
    settings = results["settings"]
    w, h, margin = 480, 320, 16
    x_max = 5 * (int(max(s["median_fps"] for s in settings) / 5) + 1)
    y_lo = 10 * int(min(s["mean_mm"] for s in settings) / 10)
    y_hi = 10 * (int(max(s["mean_mm"] for s in settings) / 10) + 1)
    pixels = [[(255, 255, 255)] * w for _ in range(h)]

    def to_px(fps, mm):
        return (margin + round((w - 2 * margin) * fps / x_max),
                h - margin - round((h - 2 * margin) * (mm - y_lo) / (y_hi - y_lo)))

    for fps in range(0, x_max + 1, 5):
        x, _ = to_px(fps, y_lo)
        for y in range(margin, h - margin + 1):
            pixels[y][x] = (220, 220, 220)
    for mm in range(y_lo, y_hi + 1, 10):
        _, y = to_px(0, mm)
        for x in range(margin, w - margin + 1):
            pixels[y][x] = (220, 220, 220)
    seeds = sorted({s["seeds_per_mode"] for s in settings})
    sizes = {m: 2 * i + 3 for i, m in enumerate(sorted({s["modes"] for s in settings}))}
    for k, seed in enumerate(seeds):
        colour = COLOURS[k % len(COLOURS)]
        marks = [to_px(s["median_fps"], s["mean_mm"])
                 for s in sorted(settings, key=lambda s: s["modes"]) if s["seeds_per_mode"] == seed]
        for (x0, y0), (x1, y1) in zip(marks, marks[1:]):
            steps = max(abs(x1 - x0), abs(y1 - y0), 1)
            for i in range(steps + 1):
                pixels[round(y0 + (y1 - y0) * i / steps)][round(x0 + (x1 - x0) * i / steps)] = colour
        for s in settings:
            if s["seeds_per_mode"] != seed:
                continue
            x, y = to_px(s["median_fps"], s["mean_mm"])
            r = sizes[s["modes"]] // 2
            for yy in range(max(0, y - r), min(h, y + r + 1)):
                for xx in range(max(0, x - r), min(w, x + r + 1)):
                    pixels[yy][xx] = colour
    write_png(path, w, h, pixels)


def report(args):
    text = open(PERFORMANCE).read()
    match = BLOCK.search(text)
    if not match:
        sys.exit("mht_scaling: docs/PERFORMANCE.md has no '<!-- mht scaling: ... -->' block")
    results = json.load(open(os.path.join(ROOT, match["path"])))
    new = text[:match.start("body")] + table(results, match["path"]) + text[match.end("body"):]
    if args.check:
        sys.exit(0 if new == text else 1)
    with open(PERFORMANCE + ".tmp", "w") as f:
        f.write(new)
    os.replace(PERFORMANCE + ".tmp", PERFORMANCE)
    plot(results, os.path.join(ROOT, os.path.dirname(match["path"]), "scaling.png"))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="what", required=True)
    r = sub.add_parser("run")
    r.add_argument("llctrack")
    r.add_argument("work")
    r.add_argument("--modes", default="1,5,10,20")
    r.add_argument("--seeds", default="8,16")
    r.add_argument("--frames", type=int, default=0)
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--results", default=RESULTS)
    t = sub.add_parser("report")
    t.add_argument("--check", action="store_true")
    args = parser.parse_args()
    run(args) if args.what == "run" else report(args)


if __name__ == "__main__":
    main()
