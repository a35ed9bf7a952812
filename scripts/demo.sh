#!/usr/bin/env bash
# The demo: the whole chain on the bundled data, on a fresh clone, headless.
#   learn the latent walking model from subject 07 (assets/cmu/amc/07),
#   synthesise one test clip of subject 39 filmed by one camera,
#   track it with the MHT, evaluate against the ground truth,
#   and draw the overlay video with a contact sheet.
# Usage: scripts/demo.sh [OUT_DIR=demo-out]   (run scripts/bootstrap.sh first)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-demo-out}"
bin=./build/llctrack
mkdir -p "$out"
step() { echo; echo "== demo: $* =="; }
start=$(date +%s)

step "1/5 learn the latent space from subject 07 (validate on 39_01)"
"$bin" learn --mocap assets/cmu/amc/07/*.amc --validate assets/cmu/amc/39/39_01.amc \
  --out "$out/model.llc" --report "$out/learn_report.json"

step "2/5 synthesise test clip 39_01 (one camera)"
"$bin" synth --mocap assets/cmu/amc/39/39_01.amc --cameras 1 --out "$out/clip"

step "3/5 track it with the MHT"
cam="$out/clip/cam0"
"$bin" track --model "$out/model.llc" --video "$cam"/video.* --camera "$cam/camera.yaml" \
  --subject "$out/clip/subject.json" --init "$out/clip/init.json" --background "$cam/background.png" \
  --method mht --out "$out/track"

step "4/5 evaluate (mean 15-marker 3-D error)"
"$bin" eval --truth "$out/clip/truth_markers.csv" --estimate "$out/track/markers.csv" \
  --report "$out/eval.json" | tee "$out/summary.txt"

step "5/5 overlay video and contact sheet"
"$bin" overlay --video "$cam"/video.* --camera "$cam/camera.yaml" --track "$out/track" \
  --subject "$out/clip/subject.json" --truth "$out/clip/truth_markers.csv" \
  --out "$out/overlay.mp4" --contact-sheet 8

echo
echo "demo finished in $(( $(date +%s) - start )) s. Outputs in $out/:"
echo "  model.llc, learn_report.json, latent.png   the learned latent space (Fig. 3)"
echo "  clip/                                      the synthetic video and its ground truth"
echo "  track/                                     markers.csv, poses.bvh, track.json"
echo "  eval.json, summary.txt                     the 15-marker error"
echo "  overlay.mp4, overlay_sheet.png             the tracked model over the video"
