#!/usr/bin/env bash
# The PETS 2009 acceptance of issue 22 (real footage): tracks walkers of
# S2.L1 View 001 in the whole, unmasked video, each from its first annotated
# frame and box (--start-frame, --person-box), --init auto, the camera from
# camera-import, a median background, a model learned from all of
# assets/cmu/amc; then scores them with scripts/pets_score.py.
#
# Usage: scripts/pets_acceptance.sh BUILD_DIR PETS_DIR WORK_DIR RESULTS.json [PERSON ...]
#   PETS_DIR holds vtest.avi and PETS2009-S2L1.xml (README there); WORK_DIR
#   receives the camera, model, background and one track folder per person
#   (reused when present: delete it to re-run); default persons 10 16 17 18
#   19, every walker of the box file with 100 to 160 annotated frames. Next
#   to RESULTS.json, RESULTS_frames.csv holds the per-frame rows
#   (scripts/pets_score.py --frames-out; plotted by scripts/plot_pets_iou.py).
# Environment: FPS (default 7, the camera's real rate), FRAMES (0: every
# annotated frame of the person; N: at most N), JOBS (parallel tracks, 1),
# TRACK_FLAGS (more `track` flags for every person, e.g. --person-box-weight 0).
set -euo pipefail
build=$1 pets=$2 work=$3 results=$4
shift 4
persons=("$@")
[ ${#persons[@]} -gt 0 ] || persons=(10 16 17 18 19)
fps=${FPS:-7} frames=${FRAMES:-0} jobs=${JOBS:-1} track_flags=${TRACK_FLAGS:-}
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$build/llctrack
mkdir -p "$work"

[ -f "$work/camera.yaml" ] ||
  "$bin" camera-import --tsai "$root/assets/pets2009/View_001.xml" --out "$work/camera.yaml"
[ -f "$work/model.json" ] ||
  "$bin" learn --mocap "$root"/assets/cmu/amc/*/*.amc --no-gplvm --out "$work/model.json" \
    > "$work/learn.log" 2>&1
[ -f "$work/background.png" ] ||
  "$bin" background --video "$pets/vtest.avi" --out "$work/background.png"

# "FIRST COUNT X,Y,W,H": the person's first annotated frame, its annotated
# frames and that frame's box (top-left corner, pixels).
first_box() {
  python3 - "$pets/PETS2009-S2L1.xml" "$1" <<'EOF'
import sys, xml.etree.ElementTree as ET
boxes = []
for frame in ET.parse(sys.argv[1]).getroot().iter("frame"):
    for obj in frame.iter("object"):
        if obj.get("id") == sys.argv[2]:
            b = obj.find("box")
            boxes.append((int(frame.get("number")), float(b.get("xc")), float(b.get("yc")),
                          float(b.get("w")), float(b.get("h"))))
n, xc, yc, w, h = min(boxes)
print(n, len(boxes), f"{xc - w / 2:.2f},{yc - h / 2:.2f},{w:.2f},{h:.2f}")
EOF
}

commands=()
runs=()
jobs_file=$work/jobs.txt
: > "$jobs_file"
for person in "${persons[@]}"; do
  read -r start count box < <(first_box "$person")
  [ "$frames" -gt 0 ] && [ "$count" -gt "$frames" ] && count=$frames
  out=$work/person_$person
  flags="--init auto --fps $fps --start-frame $start --frames $count --person-box $box"
  [ -n "$track_flags" ] && flags="$flags $track_flags"
  commands+=("llctrack track --model model.json --video vtest.avi --camera camera.yaml --background background.png --skeleton assets/cmu/amc/16/16.asf $flags --out person_$person")
  runs+=(--run "$person:$out")
  [ -f "$out/track.json" ] && continue
  echo "nice $bin track --model $work/model.json --video $pets/vtest.avi" \
    "--camera $work/camera.yaml --background $work/background.png" \
    "--skeleton $root/assets/cmu/amc/16/16.asf $flags --out $out > $work/person_$person.log 2>&1" \
    >> "$jobs_file"
done
xargs -P "$jobs" -I{} bash -c {} < "$jobs_file"

python3 "$root/scripts/pets_score.py" --boxes "$pets/PETS2009-S2L1.xml" "${runs[@]}" \
  --out "$results" --frames-out "${results%.json}_frames.csv" --command "$(printf '%s; ' "${commands[@]}")" \
  --machine "$(uname -m), $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)), shared with other work"
