#!/usr/bin/env bash
# Usage: scripts/track_speed.sh ROUNDS CLIP MODEL LLCTRACK... [-- TRACK_ARGS...]
# End-to-end speed of `llctrack track` on a synthesised clip (llctrack synth's
# folder layout, camera cam0), each binary in turn, round after round, so
# builds compared share the machine's load. Prints per run: frames, passes,
# wall s, CPU s (user + sys), frames/s end to end (frames / wall, every pass
# and the start-up counted) and CPU ms per frame. Needs GNU time
# (/usr/bin/time). Example, two builds on 2 threads:
#   scripts/track_speed.sh 2 clip model.json old/llctrack build/llctrack -- --threads 2
set -euo pipefail
[ $# -ge 4 ] || { sed -n 2,9p "$0" >&2; exit 2; }
rounds=$1 clip=$2 model=$3
shift 3
binaries=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do binaries+=("$1"); shift; done
[ $# -gt 0 ] && shift
[ -x /usr/bin/time ] || { echo "track_speed: needs GNU time at /usr/bin/time" >&2; exit 2; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for round in $(seq "$rounds"); do
  for i in "${!binaries[@]}"; do
    out=$scratch/run$i
    rm -rf "$out"
    /usr/bin/time -f "%e %U %S" -o "$scratch/time" "${binaries[$i]}" track --model "$model" \
      --video "$clip/cam0/video.mp4" --camera "$clip/cam0/camera.yaml" \
      --background "$clip/cam0/background.png" --subject "$clip/subject.json" \
      --init "$clip/init.json" --out "$out" "$@" > "$scratch/log" 2>&1 ||
      { cat "$scratch/log" >&2; exit 1; }
    python3 - "$out/track.json" "$scratch/time" "${binaries[$i]}" "$round" <<'PY'
import json, sys
track = json.load(open(sys.argv[1]))
wall, user, sys_s = map(float, open(sys.argv[2]).read().split()[-3:])
frames = len(track["frames"])
guide = track.get("heading_guide") or {}
passes = 1 + guide.get("guided_passes", 0)
load = open("/proc/loadavg").read().split()[0]
print(f"round {sys.argv[4]} {sys.argv[3]}: {frames} frames, {passes} passes, wall {wall:.1f} s, "
      f"CPU {user + sys_s:.1f} s: {frames / wall:.2f} frames/s end to end, "
      f"{1000 * (user + sys_s) / frames:.1f} CPU ms/frame (load {load})")
PY
  done
done
