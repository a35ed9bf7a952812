#!/usr/bin/env bash
# A table of bad inputs for every llctrack command (issue 23's "Found" list
# and more of the same kinds: bad numbers in every numeric flag, malformed or
# truncated files of every input format, unsafe outputs). Each case must
#   * exit with code 2,
#   * print exactly one line on stderr, "llctrack: error: ...", naming the
#     file or flag the case breaks,
#   * leave no output (the case's --out, and no lock or staging file beside
#     it), and
#   * change no input (size, mtime and inode of every input file, before and
#     after).
# Usage: tests/cli/bad_inputs.sh LLCTRACK SOURCE_DIR [NAME_FILTER] [K/N]
# K/N (0 <= K < N) runs only every N-th case from the K-th, so that ctest can
# run the table as N shards in parallel.
# Prints one line per failed case and a count; exits 1 when any case failed.
set -u
cli="$1"
src="$2"
filter="${3:-}"
shard="${4:-0/1}"
shard_k="${shard%/*}"
shard_n="${shard#*/}"
W=$(mktemp -d "${TMPDIR:-/tmp}/llctrack_bad_inputs.XXXXXX")
trap 'rm -rf "$W"' EXIT
export LC_ALL=C

A="$src/assets/cmu"
FIX="$W/fix"   # good inputs made once: a tiny model and a tiny clip
IN="$W/in"     # bad inputs, one or a few files per case
OUTS="$W/outs" # each case's --out goes here; it must stay empty
mkdir -p "$FIX/model" "$IN" "$OUTS"

fail() {
  echo "bad_inputs: $*" >&2
  exit 1
}

# --- good inputs -------------------------------------------------------------
cp -r "$A/amc/07" "$FIX/07"
cp -r "$A/amc/39" "$FIX/39"
cp "$A/bvh/07_01.bvh" "$FIX/07_01.bvh"
cp "$src/assets/pets2009/View_001.xml" "$FIX/View_001.xml"
"$cli" learn --mocap "$FIX/07/07_01.amc" --out "$FIX/model/model.json" --factors 2 \
  --em-iterations 20 --no-gplvm >/dev/null 2>"$W/learn.log" ||
  fail "could not learn the fixture model: $(cat "$W/learn.log")"
"$cli" synth --mocap "$FIX/39/39_01.amc" --out "$FIX/clip" --cameras 1 --width 160 --height 120 \
  --frames 4 --seed 5 >/dev/null 2>"$W/synth.log" || fail "could not synth: $(cat "$W/synth.log")"
M="$FIX/model/model.json"
CLIP="$FIX/clip"
V="$CLIP/cam0/video.mp4"
C="$CLIP/cam0/camera.yaml"
B="$CLIP/cam0/background.png"
S="$CLIP/subject.json"
I="$CLIP/init.json"
T="$CLIP/truth_markers.csv"
AMC="$FIX/07/07_01.amc"
ASF="$FIX/07/07.asf"
BVH="$FIX/07_01.bvh"
TSAI="$FIX/View_001.xml"
mkdir -p "$FIX/track"
cp "$T" "$FIX/track/markers.csv"
cat >"$FIX/boxes.xml" <<'EOF'
<?xml version="1.0"?>
<dataset><frame number="0"><objectlist>
<object id="1"><box h="120" w="40" xc="300" yc="300"/></object>
</objectlist></frame></dataset>
EOF

# --- the checks --------------------------------------------------------------
cases=0
failures=0
index=0 # every case that passes the name filter, run or not (the shard's count)

# Size, modification time (ns) and inode of every input: any write to, or
# replacement of, an input changes one of them; far cheaper than hashing the
# fixtures twice per case.
checksums() { find "$FIX" "$IN" -type f -printf '%p %s %T@ %i\n' | sort; }

# bad NAME WORD -- ARGS...: runs `llctrack ARGS` (where $OUT is this case's
# output path, not existing unless the case made it) and checks the rules
# above; WORD must appear in the error line.
bad() {
  local name="$1" word="$2"
  shift 3
  [ -n "$filter" ] && [[ "$name" != *$filter* ]] && return 0
  index=$((index + 1))
  [ $(((index - 1) % shard_n)) != "$shard_k" ] && return 0
  cases=$((cases + 1))
  local before_in before_outs after_in after_outs
  before_in=$(checksums)
  before_outs=$(cd "$OUTS" && find . | sort)
  "$cli" "$@" >"$W/stdout" 2>"$W/stderr" </dev/null
  local rc=$?
  after_in=$(checksums)
  after_outs=$(cd "$OUTS" && find . | sort)
  local lines why=""
  lines=$(wc -l <"$W/stderr")
  if [ "$rc" != 2 ]; then
    why="exit $rc, not 2"
  elif [ "$lines" != 1 ] || [ -n "$(tail -c1 "$W/stderr")" ]; then
    why="$lines lines on stderr, not 1"
  elif ! head -1 "$W/stderr" | grep -q '^llctrack: error: '; then
    why="no 'llctrack: error: ' prefix"
  elif ! grep -qF -- "$word" "$W/stderr"; then
    why="the error does not name '$word'"
  elif [ "$before_in" != "$after_in" ]; then
    why="an input changed: $(diff <(echo "$before_in") <(echo "$after_in") | head -3 | tr '\n' ' ')"
  elif [ "$before_outs" != "$after_outs" ]; then
    why="output left: $(diff <(echo "$before_outs") <(echo "$after_outs") | grep '^>' | head -3 | tr '\n' ' ')"
  fi
  if [ -n "$why" ]; then
    failures=$((failures + 1))
    echo "FAIL $name: $why; stderr: $(head -c 600 "$W/stderr" | tr '\n' '|')"
  fi
  rm -rf "$OUTS"/* "$OUTS"/.[!.]* 2>/dev/null
  return 0
}

# mk NAME: the path of a new bad input file $IN/<case>/NAME, content from stdin.
mk() {
  local dir="$IN/$1"
  mkdir -p "$dir"
  cat >"$dir/$2"
  echo "$dir/$2"
}
# mkcopy CASE FILE: a copy of FILE in $IN/CASE/ (to be mutated), its path.
mkcopy() {
  mkdir -p "$IN/$1"
  cp "$2" "$IN/$1/"
  echo "$IN/$1/$(basename "$2")"
}
# half FILE: cuts FILE to half its size.
half() { truncate -s $(($(stat -c %s "$1") / 2)) "$1"; }

OUT="$OUTS/out"

# track with every input good; a case overrides one of tM tV tC tS tI tB tO.
track_args() {
  echo track --model "${tM:-$M}" --video "${tV:-$V}" --camera "${tC:-$C}" --subject "${tS:-$S}" \
    --init "${tI:-$I}" --background "${tB:-$B}" --frames "${tF:-3}" --threads 1 --resolution 80x60 \
    --out "${tO:-$OUT}"
}

# shellcheck disable=SC2046
bt() { # bt NAME WORD [EXTRA...]: a track case with overrides in tM..tO
  local name="$1" word="$2"
  shift 2
  bad "$name" "$word" -- $(track_args) "$@"
}

source "$src/tests/cli/bad_inputs_cases.sh"

echo "bad_inputs: $cases cases, $failures failed"
[ "$failures" = 0 ]
