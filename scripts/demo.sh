#!/usr/bin/env bash
# The demo: the whole chain on the bundled data, on a fresh clone, headless.
#   learn the latent walking model from subject 07 (assets/cmu/amc/07),
#   synthesise test clip 39_01 of subject 39 filmed by one camera, track it
#   with the MHT and score it (llctrack experiment: error plot and summary),
#   and draw the overlay video with a contact sheet.
# Usage: scripts/demo.sh [OUT_DIR=demo-out]   (run scripts/bootstrap.sh first)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-demo-out}"
bin=./build/llctrack
mkdir -p "$out"
step() { echo; echo "== demo: $* =="; }
start=$(date +%s)

step "1/3 learn the latent space from subject 07 (validate on 39_01)"
"$bin" learn --mocap assets/cmu/amc/07/*.amc --validate assets/cmu/amc/39/39_01.amc \
  --out "$out/model.json" --report "$out/learn_report.json" --no-gplvm

step "2/3 synthesise clip 39_01 (one camera), track it with the MHT, score it"
"$bin" experiment --model "$out/model.json" --mocap assets/cmu/amc/39/39_01.amc \
  --methods mht --cameras 1 --out "$out/experiment"
cat "$out/experiment/summary.md"

step "3/3 overlay video and contact sheet"
clip="$out/experiment/clips/39_01"
cam="$clip/cam0"
track="$out/experiment/runs/39_01/cam0/mht/track"
"$bin" overlay --video "$cam"/video.* --camera "$cam/camera.yaml" --track "$track" \
  --subject "$clip/subject.json" --truth "$clip/truth_markers.csv" \
  --out "$out/overlay.mp4" --contact-sheet 8

echo
echo "demo finished in $(( $(date +%s) - start )) s. Outputs in $out/:"
echo "  model.json, learn_report.json, latent.png     the learned latent space (Fig. 3)"
echo "  experiment/summary.md, error_vs_frame.png     the 15-marker error (Fig. 4, MHT only)"
echo "  experiment/clips/39_01/                       the synthetic video and its ground truth"
echo "  experiment/runs/39_01/cam0/mht/track/         markers.csv, poses.bvh, track.json"
echo "  overlay.mp4, overlay_sheet.png                the tracked model over the video"
