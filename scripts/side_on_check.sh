#!/usr/bin/env bash
# The side-on check of issue 22's second acceptance ("a real side-on walk with
# no calibration, --camera auto --init auto, nothing else: the run completes,
# marks the frames without a person, and reaches a mean silhouette IoU of at
# least 0.6 over the frames where the whole body is in view"), on the closest
# clip the project can make: CMU 16_15 rendered by `llctrack synth` (textured
# courtyard, sensor noise and flicker) through a camera that looks across the
# walking direction, placed so that the walker enters from outside the image
# after some empty frames; tracked by `track --camera auto --init auto` with a
# model learned from subjects 07 and 39 and subject 07's skeleton (not the
# walker's); scored by scripts/side_on_score.py against the clip's truth.
#
# Usage: scripts/side_on_check.sh BUILD_DIR WORK_DIR RESULTS.json [VARIANT ...]
#   VARIANT: plain (synth's defaults, tracked as above), shadow (the clip
#   rendered with --shadow --motion-blur), three diagnostics on the plain
#   clip that add to or replace the acceptance's flags: true-camera (--camera
#   with the camera it was filmed with), fov55 (--fov 55, the true field of
#   view) and 107x80 (--resolution 107x80: the walker about as tall as a PETS
#   walker at 320x240), and one on the shadow clip: shadow-kept
#   (--keep-shadows, the cast shadow left in the silhouette); default all
#   six. WORK_DIR receives the model, the camera, the clips (clip_plain,
#   clip_shadow) and one track folder per variant (reused when present:
#   delete them to re-run).
# Environment: CLIP (default assets/cmu/amc/16/16_15.amc), DISTANCE_MM (the
# camera's distance from the walking line, 4500), HEIGHT_MM (its height
# above the ground, 1500), ENTER (the fraction of the walk at the image's
# centre, 0.72: the walker starts outside the image).
set -euo pipefail
build=$1 work=$2 results=$3
shift 3
variants=("$@")
[ ${#variants[@]} -gt 0 ] || variants=(plain shadow true-camera fov55 107x80 shadow-kept)
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$build/llctrack
mocap=${CLIP:-$root/assets/cmu/amc/16/16_15.amc}
distance=${DISTANCE_MM:-4500} height=${HEIGHT_MM:-1500} enter=${ENTER:-0.72}
mkdir -p "$work"

[ -f "$work/model.json" ] ||
  "$bin" learn --mocap "$root"/assets/cmu/amc/07/*.amc "$root"/assets/cmu/amc/39/*.amc \
    --no-gplvm --out "$work/model.json" > "$work/learn.log" 2>&1
# The walk's ground truth at a tiny size, to place the side-on camera.
[ -f "$work/probe/truth_markers.csv" ] ||
  "$bin" synth --mocap "$mocap" --cameras 1 --width 64 --height 48 --out "$work/probe" \
    > "$work/probe.log" 2>&1
python3 "$root/scripts/side_on_score.py" camera --clip "$work/probe" --distance-mm "$distance" \
  --height-mm "$height" --enter "$enter" --out "$work/side.yaml"

runs=()
commands=()
for variant in "${variants[@]}"; do
  clip=plain track_flags="--camera auto"
  case $variant in
    plain) ;;
    shadow) clip=shadow ;;
    true-camera) track_flags="--camera $work/side.yaml" ;;
    fov55) track_flags="--camera auto --fov 55" ;;
    107x80) track_flags="--camera auto --resolution 107x80" ;;
    shadow-kept) clip=shadow track_flags="--camera auto --keep-shadows" ;;
    *) echo "side_on_check.sh: unknown variant $variant" >&2; exit 2 ;;
  esac
  synth_flags=""
  [ "$clip" = shadow ] && synth_flags="--shadow --motion-blur"
  clip_dir=$work/clip_$clip out=$work/track_$variant
  [ -f "$clip_dir/manifest.json" ] ||
    nice "$bin" synth --mocap "$mocap" --camera "$work/side.yaml" $synth_flags --out "$clip_dir" \
      > "$work/synth_$clip.log" 2>&1
  [ -f "$out/track.json" ] ||
    nice "$bin" track --model "$work/model.json" --video "$clip_dir/side/video.mp4" \
      --skeleton "$root/assets/cmu/amc/07/07.asf" $track_flags --init auto --out "$out" \
      > "$work/track_$variant.log" 2>&1
  runs+=(--run "$variant:$clip_dir:$out")
  commands+=("$variant: llctrack track --model model.json --video clip_$clip/side/video.mp4 --skeleton 07.asf ${track_flags//$work\//} --init auto --out track_$variant")
done

python3 "$root/scripts/side_on_score.py" score "${runs[@]}" --camera "$work/side.yaml" \
  --diagnostic true-camera,fov55,107x80,shadow-kept \
  --out "$results" --command "scripts/side_on_check.sh; $(printf '%s; ' "${commands[@]}")" \
  --machine "$(uname -m), $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)), shared with other work"
