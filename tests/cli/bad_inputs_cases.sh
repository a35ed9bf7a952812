# The table of bad inputs run by tests/cli/bad_inputs.sh (sourced: it uses
# that script's fixtures and its bad/bt/mk/mkcopy/half helpers). One line per
# case: bad NAME WORD -- llctrack arguments, WORD being the file or flag the
# error line must name.

# Cases 1-6 of issue 23's "Found" list --------------------------------------
tO="$CLIP/cam0" bt found1-track-out-holds-its-video --out
tO="$CLIP" bt found1-track-out-holds-its-clip --out
tO="$V" bt found1-track-out-is-its-video --out
bad found1-synth-out-holds-its-mocap --out -- synth --mocap "$AMC" --out "$FIX/07" --cameras 1
bad found1-learn-out-is-its-amc --out -- learn --mocap "$AMC" --out "$AMC"
bad found1-learn-out-is-the-asf --out -- learn --mocap "$AMC" --out "$ASF"
regular=$(echo keep | mk found1-out-regular-file regular.txt)
bad found1-synth-out-is-a-regular-file --out -- synth --mocap "$AMC" --out "$regular"
tO="$regular" bt found1-track-out-is-a-regular-file --out
bad found2-learn-fps-0 --fps -- learn --mocap "$AMC" --out "$OUT" --fps 0
tiny_frame_time=$(sed 's/^Frame Time:.*/Frame Time: 1e-300/' "$BVH" | mk found2-frame-time 07_01.bvh)
bad found2-bvh-frame-time-1e-300 07_01.bvh -- learn --mocap "$tiny_frame_time" --out "$OUT"
huge=$(sed '2s/,[-0-9.]*$/,1e308/' "$T" | mk found2-estimate-1e308 markers.csv)
bad found2-eval-estimate-1e308 markers.csv -- eval --truth "$T" --estimate "$huge" --report "$OUT"
bad found2-experiment-jobs-100000 --jobs -- experiment --model "$M" --mocap "$FIX/39/39_01.amc" \
  --jobs 100000 --out "$OUT"
bad found2-synth-cameras-100000 --cameras -- synth --mocap "$AMC" --out "$OUT" --cameras 100000

# Truncated and corrupt videos (found 3), tracked to the end (--frames 0).
cut=$(mkcopy found3-mp4-half "$V")
half "$cut"
tF=0 tV="$cut" bt found3-mp4-cut-in-half video.mp4
corrupt=$(mkcopy found3-mp4-corrupt "$V")
size=$(stat -c %s "$corrupt")
head -c $((size / 3)) /dev/zero | tr '\0' '\125' |
  dd of="$corrupt" bs=1 seek=$((size / 3)) conv=notrunc status=none
tF=0 tV="$corrupt" bt found3-mp4-corrupt-in-the-middle video.mp4
mkdir -p "$IN/found3-avi"
ffmpeg -loglevel quiet -f lavfi -i testsrc=size=160x120:rate=30 -frames:v 30 -c:v mjpeg \
  "$IN/found3-avi/walk.avi" </dev/null
truncate -s $(($(stat -c %s "$IN/found3-avi/walk.avi") * 6 / 10)) "$IN/found3-avi/walk.avi"
tF=0 tV="$IN/found3-avi/walk.avi" bt found3-avi-cut-at-60-percent walk.avi
bad found3-background-of-a-cut-video walk.avi -- background --video "$IN/found3-avi/walk.avi" \
  --out "$OUT.png"
bad found3-overlay-of-a-cut-video walk.avi -- overlay --video "$IN/found3-avi/walk.avi" \
  --camera "$C" --track "$FIX/track" --subject "$S" --out "$OUT.mp4"

# Impossible geometry (found 4).
behind=$(sed 's/-2543.256844444444/2543.256844444444/' "$I" | mk found4-behind init.json)
tI="$behind" bt found4-init-behind-the-camera init.json
up5m=$(sed 's/926.7782666666666/5926.778/' "$I" | mk found4-up init.json)
tI="$up5m" bt found4-init-5-m-up init.json
far=$(sed 's/-2543.256844444444/-1002543.25/' "$I" | mk found4-far init.json)
tI="$far" bt found4-init-1-km-away init.json
heading=$(sed 's/"heading_rad": [-0-9.e]*/"heading_rad": 1e300/' "$I" | mk found4-heading init.json)
tI="$heading" bt found4-init-heading-1e300 init.json
pelvis=$(sed 's/-27.57587688888889/1e300/' "$I" | mk found4-pelvis init.json)
tI="$pelvis" bt found4-init-translation-1e300 init.json
radii=$(sed '0,/79.76343760069254/s//1e7/' "$S" | mk found4-radii subject.json)
tS="$radii" bt found4-subject-radius-1e7 subject.json
pp=$(awk '/data:/ && !d {sub(/7\.9500000000000000e\+01/, "3.2e7"); d=1} {print}' "$C" |
  mk found4-principal camera.yaml)
tC="$pp" bt found4-camera-principal-point-3.2e7 camera.yaml
big=$(sed 's/image_width: .*/image_width: 100000/; s/image_height: .*/image_height: 75000/' "$C" |
  mk found4-size camera.yaml)
tC="$big" bt found4-camera-for-100000x75000 camera.yaml
far_cam=$(awk '/^translation/ {t=1} t && /data:/ {sub(/\[ [-0-9.e+]*,/, "[ 1e300,")} {print}' "$C" |
  mk found4-camera-far camera.yaml)
tC="$far_cam" bt found4-camera-translation-1e300 camera.yaml

# experiment hides failure (found 5).
EXP=(experiment --model "$M" --mocap "$FIX/39/39_01.amc" --methods mht --cameras 1 --frames 2)
bad found5-experiment-resolution "resolution" -- "${EXP[@]}" --resolution 100x100 --out "$OUT"
bad found5-experiment-resolution-text "resolution" -- "${EXP[@]}" --resolution big --out "$OUT"
bad found5-experiment-likelihood "likelihood" -- "${EXP[@]}" --likelihood foo --out "$OUT"
bad found5-experiment-method "method" -- "${EXP[@]}" --methods mht,nope --out "$OUT"
noframes=$(sed -n '1,/^:DEGREES/p' "$FIX/39/39_01.amc" | mk found5-noframes 39_01.amc)
cp "$FIX/39/39.asf" "$IN/found5-noframes/"
bad found5-experiment-0-frame-clip 39_01.amc -- experiment --model "$M" --mocap "$noframes" \
  --methods mht --cameras 1 --out "$OUT"
bad found5-experiment-clip-twice "given twice" -- "${EXP[@]}" --mocap "$FIX/39/39_01.amc" \
  --out "$OUT"
bad found5-experiment-model-missing model.json -- experiment --model "$IN/none/model.json" \
  --mocap "$FIX/39/39_01.amc" --out "$OUT"

# Smaller (found 6).
bad found6-seed-minus-1 --seed -- synth --mocap "$AMC" --out "$OUT" --seed -1
bad found6-seed-1e23 --seed -- learn --mocap "$AMC" --out "$OUT" --seed 1e23
tI=auto bt found6-calibrate-subject-with-auto-init --calibrate-subject --calibrate-subject
bad found6-cli11-missing-flag --out -- learn --mocap "$AMC"
bad found6-cli11-unknown-flag --no-such-flag -- learn --mocap "$AMC" --out "$OUT" --no-such-flag
bad found6-overlay-out-not-mp4 o.txt -- overlay --video "$V" --camera "$C" --track "$FIX/track" \
  --subject "$S" --out "$OUTS/o.txt"

# Bad numbers in every numeric flag -----------------------------------------
# numeric FLAG "VALUES" ARGS...: one case per value: llctrack ARGS FLAG VALUE.
numeric() {
  local flag="$1" values="$2" v
  shift 2
  for v in $values; do bad "number-$1$flag=$v" "$flag" -- "$@" "$flag" "$v"; done
}
REAL="abc nan inf -inf 1e999 -1e999 0x 1,5"
INT="abc nan 1.5 1e3x 99999999999999999999 -99999999999999999999"
SEEDS="-1 1e23 1.5 abc 18446744073709551616 +1"
LEARN=(learn --mocap "$AMC" --out "$OUT")
numeric --factors "$INT 0 -1 1001" "${LEARN[@]}"
numeric --local-dim "$INT 0 101" "${LEARN[@]}"
numeric --latent-dim "$INT 0 101" "${LEARN[@]}"
numeric --neighbors "$INT 0 1001" "${LEARN[@]}"
numeric --fps "$REAL 0 -30 1001" "${LEARN[@]}"
numeric --seed "$SEEDS" "${LEARN[@]}"
numeric --variance-floor "$REAL -0.1 1.5" "${LEARN[@]}"
numeric --min-noise-deg "$REAL -1 91" "${LEARN[@]}"
numeric --em-iterations "$INT 0 -5" "${LEARN[@]}"
numeric --gplvm-iterations "$INT 0" "${LEARN[@]}"
SYNTH=(synth --mocap "$AMC" --out "$OUT")
numeric --cameras "$INT 0 65 100000" "${SYNTH[@]}"
numeric --fps "$REAL 0 1001" "${SYNTH[@]}"
numeric --width "$INT 0 15 8193" "${SYNTH[@]}"
numeric --height "$INT 0 8193" "${SYNTH[@]}"
numeric --fov "$REAL 0 171" "${SYNTH[@]}"
numeric --seed "$SEEDS" "${SYNTH[@]}"
numeric --frames "$INT -1" "${SYNTH[@]}"
CONCAT=(synth --concat "$FIX/39/39_01.amc" "$FIX/39/39_02.amc" --out "$OUT")
numeric --min-frames "$INT -1" "${CONCAT[@]}"
numeric --transition "$REAL -1 11" "${CONCAT[@]}"
numeric --turn "$REAL -181 181" "${CONCAT[@]}"
numeric --area "$REAL -1 1e6" "${CONCAT[@]}"
TRACK=($(track_args))
numeric --seed "$SEEDS" "${TRACK[@]}"
numeric --frames "$INT -1" "${TRACK[@]}"
numeric --fps "$REAL 0 -1 1001" "${TRACK[@]}"
numeric --threads "$INT -1 1025" "${TRACK[@]}"
numeric --guided-passes "$INT 0 11" "${TRACK[@]}"
numeric --noise-scale "$REAL -1 11" "${TRACK[@]}" --method pf
numeric --mht-modes "$INT 0 1001" "${TRACK[@]}"
numeric --smooth-placement-sd "abc nan -inf 0 -150" "${TRACK[@]}"
numeric --smooth-placement-across-sd "$REAL 0 100001" "${TRACK[@]}"
numeric --smooth-box-sd "abc nan -inf 0 -300" "${TRACK[@]}"
numeric --smooth-box-across-sd "$REAL 0 100001" "${TRACK[@]}"
numeric --smooth-box-gate "abc nan -inf 0 -3" "${TRACK[@]}"
numeric --smooth-pace-change-gain "abc nan -inf 0 -1" "${TRACK[@]}"
numeric --smooth-pace-change-accel "$REAL 0 100001" "${TRACK[@]}"
numeric --smooth-pace-change-drift "$REAL -1 100001" "${TRACK[@]}"
numeric --smooth-pace-change-s "$REAL -1 100001" "${TRACK[@]}"
numeric --smooth-pose-sd "$REAL -0.1 11" "${TRACK[@]}"
numeric --online-placement-sd "abc nan 0" "${TRACK[@]}" --online
numeric --placement-pace-min-span "$REAL 0 -1 2.5" "${TRACK[@]}"
numeric --mht-seeds "$INT 0 10001" "${TRACK[@]}"
numeric --mht-search-rounds "$INT -1 101" "${TRACK[@]}"
numeric --mht-round-samples "$INT 0 10001" "${TRACK[@]}"
numeric --placement "nope ''" "${TRACK[@]}"
numeric --placement-height-sd "$REAL 0 -1 1e5" "${TRACK[@]}"
numeric --placement-ground-sd "$REAL 0 -1 1e5" "${TRACK[@]}"
numeric --resolution "abc 0x0 80x 80x60x3 -80x-60 99999999999x60 7x5 5000x3750 nanxnan" "${TRACK[@]}"
numeric --method "nope ''" "${TRACK[@]}"
numeric --likelihood "nope" "${TRACK[@]}"
NOSUBJECT=($(tS=- track_args | sed 's/--subject -//') --skeleton "$FIX/39/39.asf")
numeric --person-height "$REAL 0 -1700 100 1e6" "${NOSUBJECT[@]}"
numeric --body-radius-margin "$REAL 0 0.49 2.01" "${NOSUBJECT[@]}"
numeric --cameras "$INT 0 65" "${EXP[@]}" --out "$OUT"
numeric --frames "$INT -1" "${EXP[@]}" --out "$OUT"
numeric --long "$INT -1" "${EXP[@]}" --out "$OUT"
numeric --seed "$SEEDS" "${EXP[@]}" --out "$OUT"
numeric --jobs "$INT -1 257" "${EXP[@]}" --out "$OUT"
CROSS=(experiment --cross-subject --known-body --mocap "$FIX/39/39_01.amc" "$AMC" --methods mht
  --cameras 1 --frames 2 --seeds 1 --out "$OUT")
numeric --person-height "$REAL 0 100 3000" "${CROSS[@]}"
numeric --seeds "-1 1e23 abc , 1,,x 18446744073709551616" "${CROSS[@]}"
numeric --cameras "$INT 0 65" "${CROSS[@]}"
numeric --jobs "$INT -1 257" "${CROSS[@]}"
numeric --resolution "100x100 abc 4x3" "${CROSS[@]}"
numeric --likelihood "nope" "${CROSS[@]}"
numeric --methods "nope mht,x" "${CROSS[@]}"
for v in --factors=0 --fps=nan --no-such --out=x --mocap=y --latent-dim=abc; do
  bad "number-cross-learn-args=$v" --learn-args -- "${CROSS[@]}" "--learn-args=$v"
done
for v in --mht-modes=0 --mht-seeds=abc --no-such --out=x --model=y --seed=3 --online; do
  bad "number-cross-track-args=$v" --track-args -- "${CROSS[@]}" "--track-args=$v"
done
bad "number-exp-track-args" --track-args -- "${EXP[@]}" --out "$OUT" "--track-args=--mht-modes 0"
OVERLAY=(overlay --video "$V" --camera "$C" --track "$FIX/track" --subject "$S" --out "$OUT.mp4")
numeric --contact-sheet "$INT -1 101" "${OVERLAY[@]}"
COMPARE=(likelihood-compare --clip "$CLIP" --camera cam0 --report "$OUT.json" --frames 1
  --samples-per-level 1)
numeric --frames "$INT 0 10001" "${COMPARE[@]}"
numeric --samples-per-level "$INT 0 10001" "${COMPARE[@]}"
numeric --truncation "$INT 0 1001" "${COMPARE[@]}"
numeric --silhouette-weight "$REAL -1 1e7" "${COMPARE[@]}"
numeric --threads "$INT -1 1025" "${COMPARE[@]}"
numeric --seed "$SEEDS" "${COMPARE[@]}"
numeric --resolution "abc 0x0 7x5 100000x75000" "${COMPARE[@]}"
numeric --background "nope" "${COMPARE[@]}"
IMPORT=(camera-import --tsai "$TSAI" --out "$OUT.yaml")
numeric --fit-step "$REAL 0 -1" "${IMPORT[@]}"
numeric --person-height "$REAL 0 -1 3000" "${IMPORT[@]}" --check-boxes "$FIX/boxes.xml"
numeric --frames "$INT 0 -1 256" background --video "$V" --out "$OUT.png"

# Malformed, truncated and absurd files of every input format --------------
# Runners: run_X CASE PATH runs the command that reads a file of format X.
run_camera() { tC="$2" bt "$1" "$(basename "$2")"; }
run_camera_eval() { bad "$1" "$(basename "$2")" -- eval --truth "$T" --estimate "$T" --camera "$2"; }
run_camera_synth() { bad "$1" "$(basename "$2")" -- synth --mocap "$AMC" --camera "$2" --out "$OUT"; }
run_camera_overlay() {
  bad "$1" "$(basename "$2")" -- overlay --video "$V" --camera "$2" --track "$FIX/track" \
    --subject "$S" --out "$OUT.mp4"
}
run_subject() { tS="$2" bt "$1" "$(basename "$2")"; }
run_subject_overlay() {
  bad "$1" "$(basename "$2")" -- overlay --video "$V" --camera "$C" --track "$FIX/track" \
    --subject "$2" --out "$OUT.mp4"
}
run_init() { tI="$2" bt "$1" "$(basename "$2")"; }
run_model() { tM="$2" bt "$1" "$(basename "$2")"; }
run_bvh() { bad "$1" "$(basename "$2")" -- learn --mocap "$2" --out "$OUT" --no-gplvm; }
run_bvh_synth() { bad "$1" "$(basename "$2")" -- synth --mocap "$2" --out "$OUT" --frames 2; }
run_amc() { # PATH: an .amc with a good 07.asf beside it
  mkdir -p "$(dirname "$2")" && cp "$ASF" "$(dirname "$2")/"
  bad "$1" "$(basename "$2")" -- learn --mocap "$2" --out "$OUT" --no-gplvm
}
run_asf() { # PATH: an .asf; a good .amc goes beside it (without the .asf, its error names it)
  mkdir -p "$(dirname "$2")" && cp "$AMC" "$(dirname "$2")/"
  bad "$1" 07 -- learn --mocap "$(dirname "$2")/07_01.amc" --out "$OUT" --no-gplvm
}
run_asf_skeleton() { tO= bt "$1" "$(basename "$2")" --skeleton "$2"; }
run_tsai() { bad "$1" "$(basename "$2")" -- camera-import --tsai "$2" --out "$OUT.yaml"; }
run_boxes() {
  bad "$1" "$(basename "$2")" -- camera-import --tsai "$TSAI" --out "$OUT.yaml" --check-boxes "$2"
}
run_markers_truth() { bad "$1" "$(basename "$2")" -- eval --truth "$2" --estimate "$T"; }
run_markers_estimate() {
  bad "$1" "$(basename "$2")" -- eval --truth "$T" --estimate "$2" --report "$OUT.json"
}
run_markers_overlay() {
  bad "$1" "$(basename "$2")" -- overlay --video "$V" --camera "$C" --track "$(dirname "$2")" \
    --subject "$S" --out "$OUT.mp4"
}
run_video() { tF=0 tV="$2" bt "$1" "$(basename "$2")"; }
run_video_background() { bad "$1" "$(basename "$2")" -- background --video "$2" --out "$OUT.png"; }
run_video_overlay() {
  bad "$1" "$(basename "$2")" -- overlay --video "$2" --camera "$C" --track "$FIX/track" \
    --subject "$S" --out "$OUT.mp4"
}
run_background() { tB="$2" bt "$1" "$(basename "$2")"; }

# generic FORMAT GOOD NAME RUNNER...: the damage any file can take (missing,
# empty, cut in half, a folder, binary noise, one byte, cut to its first
# line) for a file named NAME read by each RUNNER.
generic() {
  local format="$1" good="$2" name="$3" runner p
  shift 3
  for runner in "$@"; do
    local c="$format-$runner"
    "$runner" "$c-missing" "$IN/$c-missing/$name"
    p=$(mk "$c-empty" "$name" </dev/null) && "$runner" "$c-empty" "$p"
    p=$(mk "$c-half" "$name" <"$good") && half "$p" && "$runner" "$c-half" "$p"
    mkdir -p "$IN/$c-folder/$name/x" && "$runner" "$c-folder" "$IN/$c-folder/$name"
    p=$(head -c 3000 "$V" | mk "$c-binary" "$name") && "$runner" "$c-binary" "$p"
    p=$(head -c 1 "$good" | mk "$c-one-byte" "$name") && "$runner" "$c-one-byte" "$p"
    p=$(head -n 1 "$good" | mk "$c-first-line" "$name") && "$runner" "$c-first-line" "$p"
  done
}
# edit FORMAT CASE RUNNER GOOD NAME SED_SCRIPT: GOOD edited by sed, as NAME.
edit() {
  local p
  p=$(sed -e "$6" "$4" | mk "$1-$2" "$5")
  cmp -s "$p" "$4" && echo "FAIL $1-$2: the edit '$6' changed nothing"
  "$3" "$1-$2" "$p"
}

generic camera "$C" camera.yaml run_camera run_camera_eval run_camera_synth run_camera_overlay
cam() { edit camera "$1" run_camera "$C" camera.yaml "$2"; }
cam not-yaml 's/^name:.*/name: [unclosed/'
cam no-camera-matrix '/^camera_matrix/,/data:/d'
cam matrix-8-values '0,/0\., 0\., 1\. \]/s//0., 1. ]/'
cam matrix-text '0,/1.5367857015769329e+02/s//six/'
cam focal-zero 's/1.5367857015769329e+02/0./g'
cam focal-negative 's/1.5367857015769329e+02/-614.7/g'
cam focal-nan 's/1.5367857015769329e+02/.nan/g'
cam focal-inf 's/1.5367857015769329e+02/.inf/g'
cam focal-huge 's/1.5367857015769329e+02/1e300/g'
cam fx-fy-apart '0,/1.5367857015769329e+02/s//6.0e+03/'
cam size-zero 's/image_width: .*/image_width: 0/'
cam size-negative 's/image_height: .*/image_height: -480/'
cam size-text 's/image_width: .*/image_width: wide/'
cam size-fraction 's/image_width: .*/image_width: 640.5/'
cam rotation-scaled 's/6.7755127446433572e-01/0.9/'
cam rotation-reflected 's/data: \[ 6.7755127446433572e-01, -1.3877787807814457e-17,/data: [ -6.7755127446433572e-01, 1.3877787807814457e-17,/; s/-7.3547554036266527e-01, 1.6183971898934274e-01,/7.3547554036266527e-01, 1.6183971898934274e-01,/'
cam rotation-nan 's/6.7755127446433572e-01/.nan/'
cam rows-wrong 's/rows: 3/rows: 4/'
cam distortion-nan 's/data: \[ 0., 0., 0., 0., 0. \]/data: [ .nan, 0., 0., 0., 0. ]/'
cam distortion-huge 's/data: \[ 0., 0., 0., 0., 0. \]/data: [ 1e30, 0., 0., 0., 0. ]/'
cam distortion-cols-99 '/^distortion_coefficients/,/data/s/cols: 5/cols: 99/'
cam control-char 's/^name: cam0/name: cam\x01/'
cam invalid-utf8 's/^name: cam0/name: cam\xff/'
cam tab-indent 's/^   rows: 3/\trows: 3/'
cam alias-bomb '1a a: &a [x,x,x,x,x,x,x,x,x]\nb: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]\nc: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]\nd: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]\ne: [*d,*d,*d,*d,*d,*d,*d,*d,*d]'

generic subject "$S" subject.json run_subject run_subject_overlay
sub() { edit subject "$1" run_subject "$S" subject.json "$2"; }
sub not-an-object 's/^{/[/; s/^}/]/'
sub wrong-format 's/"llctrack.subject"/"llctrack.init"/'
sub radius-nan '0,/79.76343760069254/s//NaN/'
sub radius-huge-literal '0,/79.76343760069254/s//1e999/'
sub radius-zero '0,/79.76343760069254/s//0/'
sub radius-negative '0,/79.76343760069254/s//-80/'
sub radius-string '0,/79.76343760069254/s//"80"/'
sub radius-tiny '0,/79.76343760069254/s//0.001/'
sub radius-three-values '0,/87.28829020453148/s//87.2, 90/'
sub radii-missing 's/"radii_mm"/"radii_in"/'
sub head-scale-nan 's/"head_length_scale": 1.0/"head_length_scale": -1/'
sub include-feet-number 's/"include_feet": true/"include_feet": 7/'
sub trailing-garbage '$a garbage'
sub duplicate-key 's/"head_length_scale": 1.0,/"head_length_scale": 1.0, "head_length_scale": 1e300,/'
p=$(printf '%0.s[' $(seq 1 20000) | mk subject-deep-nesting subject.json) && run_subject subject-deep-nesting "$p"

generic init "$I" init.json run_init
ini() { edit init "$1" run_init "$I" init.json "$2"; }
ini not-an-object 's/^{/[/; s/^}/]/'
ini wrong-format 's/"llctrack.init"/"llctrack.subject"/'
ini version-2 's/"version": 1/"version": 2/'
ini pelvis-two-values 's/-2543.256844444444/ /; s/926.7782666666666,/926.7782666666666/'
ini pelvis-nan 's/-27.57587688888889/NaN/'
ini pelvis-string 's/-27.57587688888889/"x"/'
ini pelvis-huge-literal 's/-27.57587688888889/-1e999/'
ini heading-missing '/"heading_rad"/d'
ini heading-string 's/"heading_rad": [-0-9.e]*/"heading_rad": "north"/'
ini angle-huge 's/"lfemur.rx": [-0-9.e]*/"lfemur.rx": 1e300/'
ini angle-nan 's/"lfemur.rx": [-0-9.e]*/"lfemur.rx": NaN/'
ini angle-unknown-joint 's/"lfemur.rx"/"tail.rx"/'
ini y-rad-array 's/"y_rad": {/"y_rad": [/; s/^  }$/  ]/'

generic model "$M" model.json run_model
mdl() { edit model "$1" run_model "$M" model.json "$2"; }
mdl not-an-object '1s/^{/[/'
mdl wrong-format '0,/"llctrack-model"/s//"llctrack-modem"/'
mdl version-2 '0,/"version": *1,/s//"version": 2,/'
mdl flipped-digit '0,/\([0-9]\)\.\([0-9]\)/s//\1.9\2/'
p=$(mkcopy model-truncated-tail "$M") && truncate -s -20 "$p" && run_model model-truncated-tail "$p"

generic bvh "$BVH" 07_01.bvh run_bvh run_bvh_synth
bv() { edit bvh "$1" run_bvh "$BVH" 07_01.bvh "$2"; }
bv frame-time-0 's/^Frame Time:.*/Frame Time: 0/'
bv frame-time-negative 's/^Frame Time:.*/Frame Time: -0.01/'
bv frame-time-nan 's/^Frame Time:.*/Frame Time: nan/'
bv frame-time-text 's/^Frame Time:.*/Frame Time: fast/'
bv frame-time-huge 's/^Frame Time:.*/Frame Time: 1e300/'
bv frames-negative 's/^Frames:.*/Frames: -5/'
bv frames-zero 's/^Frames:.*/Frames: 0/'
bv frames-more-than-given 's/^Frames:.*/Frames: 100000/'
bv frames-huge 's/^Frames:.*/Frames: 99999999999999999999/'
bv frames-text 's/^Frames:.*/Frames: many/'
bv no-motion '/^MOTION/,$d'
bv channels-7 '0,/CHANNELS 3/s//CHANNELS 7/'
bv channels-unknown '0,/CHANNELS 3 Zrotation/s//CHANNELS 3 Wrotation/'
bv channels-negative '0,/CHANNELS 3/s//CHANNELS -3/'
bv offset-nan '0,/OFFSET 1.85590/s//OFFSET nan/'
bv offset-huge '0,/OFFSET 1.85590/s//OFFSET 1e300/'
bv unbalanced-brace '0,/^\t}/s///'
bv value-nan '$s/^[-0-9.e]*/nan/'
bv value-huge '$s/^[-0-9.e]*/1e300/'
bv value-text '$s/^[-0-9.e]*/x/'
bv short-last-line '$s/ [^ ]*$//'
bv no-hierarchy '1s/HIERARCHY/HIERARCHX/'
bv root-without-name '0,/ROOT Hips/s//ROOT/'
p=$({ echo HIERARCHY; echo "ROOT r"; echo "{"; echo "OFFSET 0 0 0"; echo "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation"
  for _ in $(seq 1 20000); do echo "JOINT j"; echo "{"; echo "OFFSET 0 1 0"; echo "CHANNELS 3 Zrotation Yrotation Xrotation"; done
  for _ in $(seq 1 20001); do echo "}"; done; echo MOTION; echo "Frames: 0"; echo "Frame Time: 0.01"; } | mk bvh-20000-nested 07_01.bvh)
run_bvh bvh-20000-nested "$p"

generic amc "$AMC" 07_01.amc run_amc
am() { edit amc "$1" run_amc "$AMC" 07_01.amc "$2"; }
am value-nan '0,/^lowerback -6.36782/s//lowerback nan/'
am value-huge '0,/^lowerback -6.36782/s//lowerback 1e300/'
am value-text '0,/^lowerback -6.36782/s//lowerback x/'
am too-few-values '0,/^lowerback -6.36782 -4.70696 -6.683/s//lowerback -6.36782/'
am too-many-values '0,/^lowerback -6.36782 -4.70696 -6.683/s//lowerback -6.36782 -4.70696 -6.683 1 2/'
am unknown-bone '0,/^lowerback/s//tail/'
am frame-number-text '0,/^1$/s//one/'
am frames-out-of-order '0,/^2$/s//7/'
am no-frames '/^1$/,$d'
am value-before-frame '/^:DEGREES/a root 0 0 0 0 0 0'

generic asf "$ASF" 07.asf run_asf run_asf_skeleton
af() { edit asf "$1" run_asf "$ASF" 07.asf "$2"; }
af length-nan '0,/length 2.68184/s//length nan/'
af length-huge '0,/length 2.68184/s//length 1e300/'
af length-negative '0,/length 2.68184/s//length -2/'
af length-text '0,/length 2.68184/s//length long/'
af direction-two-values '0,/direction 0.692024 -0.648617 0.316857/s//direction 0.6 0.6/'
af direction-zero '0,/direction 0.692024 -0.648617 0.316857/s//direction 0 0 0/'
af units-length-zero 's/  length 0.45/  length 0/'
af units-angle-unknown 's/  angle deg/  angle grad/'
af dof-unknown '0,/dof rx$/s//dof rw/'
af limits-nan '0,/limits (-10.0 170.0)/s//limits (nan 170.0)/'
af limits-reversed '0,/limits (-10.0 170.0)/s//limits (170.0 -10.0)/'
af hierarchy-unknown-bone 's/^    lfemur ltibia/    lfemur nobone/'
af hierarchy-cycle 's/^    ltibia lfoot/    ltibia lfoot lfemur/'
af duplicate-bone '0,/name ltoes/s//name lfoot/'
af no-bonedata 's/^:bonedata/:bonedatx/'
af no-hierarchy '/^:hierarchy/,$d'
af root-order-unknown 's/order TX TY TZ RX RY RZ/order TX TY TQ RX RY RZ/'
af axis-nan '0,/axis 0 0 20  XYZ/s//axis nan 0 20  XYZ/'
af axis-order-unknown '0,/axis 0 0 20  XYZ/s//axis 0 0 20  XYW/'
af begin-without-end '0,/^  end/s///'
af limits-without-parentheses '0,/limits (-10.0 170.0)/s//limits -10.0 170.0/'
af limits-unclosed '0,/limits (-10.0 170.0)/s//limits (-10.0 170.0/'
af limits-unopened '0,/limits (-10.0 170.0)/s//limits -10.0 170.0)/'
af limits-three-numbers '0,/limits (-10.0 170.0)/s//limits (-10.0 170.0 5)/'
af limits-extra-number '0,/limits (-10.0 170.0)/s//limits (-10.0 170.0) 5/'
af limits-nested '0,/limits (-10.0 170.0)/s//limits ((-10.0 170.0))/'
af limits-empty '0,/limits (-10.0 170.0)/s//limits/'
af limits-continuation-bare '0,/^           (-70.0 70.0)/s//           -70.0 70.0/'
af bone-entry-unknown '0,/length 2.68184/s//lenght 2.68184/'

generic tsai "$TSAI" View_001.xml run_tsai
ts() { edit tsai "$1" run_tsai "$TSAI" View_001.xml "$2"; }
ts not-xml 's/<Camera /<Camera </'
ts root-other 's/<Camera /<Camerb /; s/<\/Camera>/<\/Camerb>/'
ts no-geometry '/<Geometry/d'
ts no-intrinsic '/<Intrinsic/d'
ts no-extrinsic '/<Extrinsic/d'
ts missing-kappa1 's/ kappa1="[^"]*"//'
ts focal-text 's/focal="[^"]*"/focal="5.5mm"/'
ts focal-zero 's/focal="[^"]*"/focal="0"/'
ts focal-negative 's/focal="[^"]*"/focal="-5"/'
ts focal-nan 's/focal="[^"]*"/focal="nan"/'
ts focal-huge 's/focal="[^"]*"/focal="1e300"/'
ts width-zero 's/width="768"/width="0"/'
ts width-negative 's/width="768"/width="-768"/'
ts width-huge 's/width="768"/width="100000"/'
ts width-fraction 's/width="768"/width="768.5"/'
ts dpx-inconsistent 's/dpx="[^"]*"/dpx="1.0"/'
ts dx-zero 's/ dx="[^"]*"/ dx="0"/'
ts sx-zero 's/sx="[^"]*"/sx="0"/'
ts kappa1-huge 's/kappa1="[^"]*"/kappa1="1e300"/'
ts kappa1-nan 's/kappa1="[^"]*"/kappa1="nan"/'
ts cx-outside 's/cx="[^"]*"/cx="1e7"/'
ts translation-huge 's/tz="[^"]*"/tz="1e300"/'
ts translation-nan 's/tz="[^"]*"/tz="nan"/'
ts rotation-huge 's/rx="[^"]*"/rx="1e300"/'
ts rotation-inf 's/rx="[^"]*"/rx="inf"/'
ts billion-laughs '1a <!DOCTYPE Camera [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;"><!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;"><!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;"><!ENTITY e "&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;"><!ENTITY f "&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;"><!ENTITY g "&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;">]>
s/focal="[^"]*"/focal="\&g;"/'
ts external-entity '1a <!DOCTYPE Camera [<!ENTITY x SYSTEM "file:///etc/hostname">]>
s/focal="[^"]*"/focal="\&x;"/'
p=$({ head -1 "$TSAI"; printf '%0.s<a>' $(seq 1 20000); } | mk tsai-deep-nesting View_001.xml) && run_tsai tsai-deep-nesting "$p"

generic boxes "$FIX/boxes.xml" boxes.xml run_boxes
bx() { edit boxes "$1" run_boxes "$FIX/boxes.xml" boxes.xml "$2"; }
bx root-other 's/<dataset>/<datasets>/; s/<\/dataset>/<\/datasets>/'
bx not-xml 's/<objectlist>/<objectlist/'
bx height-negative 's/h="120"/h="-120"/'
bx height-zero 's/h="120"/h="0"/'
bx height-nan 's/h="120"/h="nan"/'
bx height-text 's/h="120"/h="tall"/'
bx width-huge-literal 's/w="40"/w="1e999"/'
bx missing-xc 's/ xc="300"//'
bx frame-text 's/number="0"/number="zero"/'
bx frame-fraction 's/number="0"/number="0.5"/'
bx frame-negative 's/number="0"/number="-1"/'
bx id-text 's/id="1"/id="one"/'
bx box-outside-object 's/<object id="1">//; s/<\/object>//'
bx object-outside-frame 's/<frame number="0">//; s/<\/frame>//'

generic markers "$T" truth_markers.csv run_markers_truth
generic markers "$T" markers.csv run_markers_estimate run_markers_overlay
mk_() { edit markers "$1" run_markers_estimate "$T" markers.csv "$2"; }
mk_ header-only '2,$d'
mk_ header-missing '1d'
mk_ header-other '1s/.*/frame,marker,x,y,z/'
mk_ value-nan '2s/,[-0-9.]*$/,nan/'
mk_ value-inf '2s/,[-0-9.]*$/,inf/'
mk_ value-text '2s/,[-0-9.]*$/,abc/'
mk_ value-huge '2s/,[-0-9.]*$/,1e308/'
mk_ value-missing '2s/,[-0-9.]*$//'
mk_ value-extra '2s/$/,7/'
mk_ frame-negative '2s/^0,/-1,/'
mk_ frame-text '2s/^0,/zero,/'
mk_ frame-huge '2s/^0,/99999999999999999999,/'
mk_ marker-unknown '2s/,pelvis,/,tail,/'
mk_ marker-twice '3s/,thorax,/,pelvis,/'
mk_ marker-missing '3d'
mk_ frames-out-of-order 's/^1,/7,/'
p=$(sed '2s/,[-0-9.]*$/,nan/' "$T" | mk markers-overlay-nan markers.csv) && run_markers_overlay markers-overlay-nan "$p"

generic video "$V" video.mp4 run_video run_video_background run_video_overlay
p=$(echo "not a video" | mk video-text video.mp4) && run_video video-text "$p"
mkdir -p "$IN/video-still"
ffmpeg -loglevel quiet -f lavfi -i color=c=gray:size=160x120 -frames:v 1 "$IN/video-still/still.png" </dev/null
STILL="$IN/video-still/still.png"
run_video video-still-image "$STILL"
run_video_background video-still-image-background "$STILL"
run_video_overlay video-still-image-overlay "$STILL"
bad video-still-image-frames-1-learned-background still.png -- track --model "$M" \
  --video "$STILL" --camera "$C" --subject "$S" --init "$I" --frames 1 --threads 1 --out "$OUT"
still_jpeg=$(mkdir -p "$IN/video-still-jpeg" && ffmpeg -loglevel quiet -i "$STILL" \
  "$IN/video-still-jpeg/frame.mp4.jpg" </dev/null && echo "$IN/video-still-jpeg/frame.mp4.jpg")
run_video video-still-jpeg "$still_jpeg"
mkdir -p "$IN/video-size"
ffmpeg -loglevel quiet -f lavfi -i testsrc=size=64x64:rate=30 -frames:v 10 -c:v mjpeg "$IN/video-size/square.avi" </dev/null
run_video video-other-aspect-ratio "$IN/video-size/square.avi"
mkdir -p "$IN/video-audio"
ffmpeg -loglevel quiet -f lavfi -i sine=frequency=440:duration=1 "$IN/video-audio/sound.mp4" </dev/null
run_video video-audio-only "$IN/video-audio/sound.mp4"
run_video_background video-audio-only-background "$IN/video-audio/sound.mp4"

generic background "$B" background.png run_background
ffmpeg -loglevel quiet -f lavfi -i color=c=gray:size=64x64 -frames:v 1 "$IN/video-still/small.png" </dev/null
run_background background-other-size "$IN/video-still/small.png"

# Unsafe outputs of every command --------------------------------------------
foreign="$IN/out-foreign/mine"
mkdir -p "$foreign" && echo "my notes" >"$foreign/notes.txt"
folder_out="$IN/out-folder/a-folder"
mkdir -p "$folder_out/x"
# unsafe_folder NAME INPUT_FOLDER ARGS-BEFORE-OUT...: a command whose --out is a folder
unsafe_folder() {
  local name="$1" input_folder="$2"
  shift 2
  bad "out-$name-holds-an-input" --out -- "$@" --out "$input_folder"
  bad "out-$name-is-a-file" --out -- "$@" --out "$regular"
  bad "out-$name-foreign-folder" --out -- "$@" --out "$foreign"
  bad "out-$name-root" --out -- "$@" --out /
}
# unsafe_file NAME FLAG INPUT ARGS...: a command writing the file FLAG
unsafe_file() {
  local name="$1" flag="$2" input="$3"
  shift 3
  bad "out-$name-is-an-input" "$flag" -- "$@" "$flag" "$input"
  bad "out-$name-is-a-folder" "$flag" -- "$@" "$flag" "$folder_out"
  bad "out-$name-in-a-missing-folder" "$flag" -- "$@" "$flag" "$IN/none/x/out.file"
}
unsafe_folder synth "$FIX/07" synth --mocap "$AMC" --cameras 1 --frames 2
unsafe_folder track "$CLIP" $(tO=- track_args | sed 's/--out -//')
unsafe_folder experiment "$FIX/39" "${EXP[@]}"
unsafe_folder cross-subject "$FIX/39" "${CROSS[@]:0:${#CROSS[@]}-2}"
unsafe_file learn --out "$AMC" learn --mocap "$AMC"
unsafe_file learn-report --report "$ASF" learn --mocap "$AMC" --out "$OUT"
unsafe_file learn-latent-plot --latent-plot "$AMC" learn --mocap "$AMC" --out "$OUT"
unsafe_file learn-latent-csv --latent-csv "$AMC" learn --mocap "$AMC" --out "$OUT"
bad out-learn-report-is-out --report -- learn --mocap "$AMC" --out "$OUT" --report "$OUT"
unsafe_file eval --report "$T" eval --truth "$T" --estimate "$FIX/track/markers.csv"
unsafe_file overlay --out "$V" overlay --video "$V" --camera "$C" --track "$FIX/track" --subject "$S"
unsafe_file compare --report "$CLIP/init.json" likelihood-compare --clip "$CLIP" --camera cam0 \
  --frames 1 --samples-per-level 1
unsafe_file camera-import --out "$TSAI" camera-import --tsai "$TSAI"
unsafe_file background --out "$V" background --video "$V"

# Other bad arguments --------------------------------------------------------
bad args-no-subcommand "subcommand" --
bad args-unknown-subcommand "nope" -- nope
bad args-two-mocaps-synth --concat -- synth --mocap "$AMC" --concat "$AMC" --out "$OUT"
bad args-concat-option-without-concat --min-frames -- synth --mocap "$AMC" --min-frames 5 --out "$OUT"
bad args-camera-with-cameras --cameras -- synth --mocap "$AMC" --camera "$C" --cameras 2 --out "$OUT"
bad args-mocap-not-mocap mocap.txt -- learn --mocap "$(echo x | mk args-mocap-txt mocap.txt)" --out "$OUT"
bad args-amc-without-asf 39_02.amc -- learn --mocap "$(mkcopy args-amc-alone "$FIX/39/39_02.amc")" \
  --out "$OUT"
bad args-compare-camera-unknown cam9 -- likelihood-compare --clip "$CLIP" --camera cam9 \
  --report "$OUT.json"
bad args-compare-clip-not-a-clip "$(basename "$FIX/39")" -- likelihood-compare --clip "$FIX/39" \
  --camera cam0 --report "$OUT.json"
bad args-overlay-track-without-markers markers.csv -- overlay --video "$V" --camera "$C" \
  --track "$FIX/39" --subject "$S" --out "$OUT.mp4"
bad args-experiment-quick-without-cross --quick -- "${EXP[@]}" --quick --out "$OUT"
bad args-cross-one-person "one person" -- experiment --cross-subject --mocap "$FIX/39/39_01.amc" \
  "$FIX/39/39_02.amc" --methods mht --cameras 1 --out "$OUT"
bad args-cross-with-model --model -- "${CROSS[@]}" --model "$M"
bad args-cross-with-long --long -- "${CROSS[@]}" --long 600
bad args-cross-clip-missing 39_77.amc -- experiment --cross-subject --mocap "$FIX/39/39_77.amc" \
  "$AMC" --out "$OUT"
bad args-cross-clip-no-frames 39_01.amc -- experiment --cross-subject --mocap "$noframes" "$AMC" \
  --out "$OUT"
bad args-track-gplvm-missing gplvm.json -- $(track_args) --gplvm "$IN/none/gplvm.json"
bad args-track-priors-bad priors.json -- $(track_args) --priors "$(echo '{}' | mk args-priors priors.json)"

# learn with the GPLVM on fewer frames than its active set: refused before EM.
short_amc=$(awk '$0 == "201" { exit } { print }' "$AMC" | mk learn-gplvm-short-clip 07_01.amc)
cp "$ASF" "$(dirname "$short_amc")/"
bad learn-gplvm-short-clip "active set" -- learn --mocap "$short_amc" --out "$OUT"

# Found by a hostile sweep of the newer flags -------------------------------
# An empty value reads as no value: refused for every command.
bad sweep-empty-camera --camera -- $(tC=- track_args | sed 's/--camera -//') --camera ""
bad sweep-empty-person-box --person-box -- $(track_args) --person-box ""
bad sweep-empty-plan --plan -- "${EXP[@]}" --out "$OUT" --plan ""
bad sweep-empty-report --report -- eval --truth "$T" --estimate "$T" --report ""
# --person-box or --boxes' box must mark a trackable person in the frames.
for v in 0x10,1,20,40 500,500,10,40 1e308,1e308,10,10 0,0,1e308,1e308 -1000,-1000,10,40 \
  0,0,0.001,0.001 10,10,40,4 -1e300,-1e300,2e300,2e300 -1000,-1000,2080,2060; do
  bad "sweep-person-box=$v" --person-box -- $(track_args) --person-box "$v"
done
far_box=$(sed 's/xc="300"/xc="30000"/' "$FIX/boxes.xml" | mk sweep-boxes-outside boxes.xml)
bad sweep-boxes-box-outside-the-image boxes.xml -- $(track_args) --boxes "$far_box" --person 1
# Flags that the others make unused are refused, not ignored.
bad sweep-track-fov-without-auto-camera --fov -- $(track_args) --fov 60
bad sweep-track-person-height-with-subject --person-height -- $(track_args) --person-height 1800
bad sweep-track-person-margin-without-a-box --person-margin -- $(track_args) --person-margin 0.5
bad sweep-track-body-radius-margin-with-subject --body-radius-margin -- $(track_args) \
  --body-radius-margin 1.1
bad sweep-track-body-fit-hips-with-subject --body-fit-hips -- $(track_args) --body-fit-hips
bad sweep-track-body-fit-lengths-with-subject --body-fit-lengths -- $(track_args) --body-fit-lengths
bad sweep-track-noise-scale-with-mht --noise-scale -- $(track_args) --noise-scale 2
bad sweep-track-analytic-model-without-analytic --analytic-model -- $(track_args) \
  --analytic-model fast
bad sweep-track-analytic-model-unknown --analytic-model -- $(track_args) --likelihood analytic \
  --analytic-model quick
bad sweep-camera-import-person-height-without-boxes --person-height -- "${IMPORT[@]}" \
  --person-height 1800
bad sweep-experiment-person-height-without-cross --person-height -- "${EXP[@]}" \
  --person-height 1800 --out "$OUT"
bad sweep-cross-person-height-with-known-body --person-height -- "${CROSS[@]}" --person-height 1800
# Lists with empty or repeated items (repeated runs would share a folder).
for v in 1,,2 1, ,1 1,1; do bad "sweep-seeds=$v" --seeds -- "${CROSS[@]}" --seeds "$v"; done
EXP_ANY=(experiment --model "$M" --mocap "$FIX/39/39_01.amc" --cameras 1 --frames 2 --out "$OUT")
for v in mht,mht mht, mht,,pf; do bad "sweep-methods=$v" --methods -- "${EXP_ANY[@]}" --methods "$v"; done
# A track of frames the video does not have.
late=$(awk -F, 'NR == 1 { print; next } { $1 = $1 + 100; print }' OFS=, "$T" |
  mk sweep-overlay-late markers.csv)
bad sweep-overlay-track-beyond-the-video markers.csv -- overlay --video "$V" --camera "$C" \
  --track "$(dirname "$late")" --subject "$S" --out "$OUT.mp4" --contact-sheet 3
# learn: a latent plot it cannot write (was found after the model was written); a clip twice.
bad sweep-learn-latent-plot-txt --latent-plot -- learn --mocap "$AMC" --out "$OUT" \
  --latent-plot "$OUT.txt" --no-gplvm
bad sweep-learn-mocap-twice --mocap -- learn --mocap "$AMC" "$AMC" --out "$OUT" --no-gplvm
bad sweep-synth-two-cameras-one-name camera.yaml -- synth --mocap "$AMC" --camera "$C" \
  "$(mkcopy sweep-synth-camera "$C")" --out "$OUT" --frames 2
# A folder where a file goes is named as one.
bad sweep-eval-truth-a-folder "is a folder" -- eval --truth "$FIX/39" --estimate "$T"
bad sweep-synth-asf-a-folder "is a folder" -- synth --mocap "$AMC" --asf "$FIX/39" --out "$OUT"
# experiment-run: a method no experiment runs; track arguments track refuses.
PLANX="$FIX/plan-experiment"
"$cli" "${EXP[@]}" --out "$PLANX" --plan "$FIX/plan.txt" >/dev/null 2>&1 ||
  fail "could not write the experiment plan"
read -r -a plan_line <"$FIX/plan.txt"
bad sweep-experiment-run-unknown-method nope -- experiment-run --out "$PLANX" \
  --run 39_01/cam0/nope
for extra in --nope "--frames abc" "--video $V"; do
  # shellcheck disable=SC2086
  bad "sweep-experiment-run-track-args=$extra" "${extra%% *}" -- "${plan_line[@]:1}" $extra
done
