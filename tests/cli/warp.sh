#!/usr/bin/env bash
# geri warp and geri morph from the command line: identity maps return the file, every channel
# keeps its name, a morph writes its N frames with the first one the first image, and bad
# input is refused with one message, exit 2 for usage and 1 for bad files, and nothing written.
# Usage: warp.sh GERI OUTDIR   (needs oiiotool, from openimageio-tools)
#
# The time goes into starting processes, not into warping: geri, oiiotool and idiff each spend
# about 0.3 s of CPU loading OpenImageIO's ~270 shared libraries (most bound at load), while a
# warp of these 48×32 images takes a few milliseconds. So the inputs are made by one oiiotool,
# the geri runs (independent of each other) run side by side, and every comparison is one
# oiiotool at the end.
set -euo pipefail
geri=$1 out=$2
fail() {
  echo "FAIL: $*"
  exit 1
}
rm -rf "$out" && mkdir -p "$out/bad" "$out/runs"

# Inputs: a ramp with noise and depth/id channels, a copy 3 pixels to the right, and a small grey.
oiiotool --pattern fill:topleft=0,0,0:topright=1,0,0:bottomleft=0,1,0:bottomright=1,1,1 48x32 3 \
  --pattern noise:type=uniform:seed=3 48x32 1 --chappend --pattern constant:color=1 48x32 1 --chappend \
  --pattern noise:type=uniform:seed=4 48x32 1 --chappend --chnames R,G,B,A,Z,objectId -d float -o "$out/a.exr" \
  --origin +3+0 --fullsize 48x32+0+0 --croptofull -o "$out/b.exr" \
  --pattern constant:color=0.5,0.5,0.5 20x20 3 -d float -o "$out/small.exr"
cat >"$out/shift.json" <<'EOF'
{"pairs": [{"from": [[10, 10], [30, 12]], "to": [[13, 10], [33, 12]]},
           {"from": [[12, 25], [14, 5]], "to": [[15, 25], [17, 5]]}]}
EOF
echo '{"pairs": [{"from": [[1, 1], [5, 1]], "to": [[3, 3], [3, 3]]}]}' >"$out/zero.json"
echo '{"pairs": [{"from": [[0, 0], [4, 0]], "to": [[4, 0], [0, 0]]}]}' >"$out/opposite.json"

# Runs "$@" in the background as run NAME: its exit status, stdout and stderr under runs/.
# At most two at a time (the cores a test may take).
run() {
  local name=$1
  shift
  while [ "$(jobs -rp | wc -l)" -ge 2 ]; do wait -n || true; done
  (
    code=0
    "$@" >"$out/runs/$name.out" 2>"$out/runs/$name.err" || code=$?
    echo $code >"$out/runs/$name.status"
  ) &
}
status() { cat "$out/runs/$1.status"; }

a=$out/a.exr
# 1. The identity map with an interpolating filter (checked below: it returns the file's pixels exactly).
run id-box "$geri" warp "$a" "$out/id-box.exr" --affine 1,0,0,0,1,0 --filter box -q
# 2. A whole-pixel shift, by matrix and by line pairs (checked below: the shifted copy; the three
# columns the shift uncovers are black in the warp and in b.exr alike).
run shift-affine "$geri" warp "$a" "$out/shift-affine.exr" --affine 1,0,3,0,1,0 --filter catmull-rom -q
run shift-lines "$geri" warp "$a" "$out/shift-lines.exr" --lines "$out/shift.json" -q
# 4. A morph writes frames 0 … N−1 (checked below: frame 0 is the first image).
run morph "$geri" morph "$a" "$out/b.exr" --lines "$out/shift.json" --frames 3 -o "$out/morph/m.####.exr" -q
# 5. Refused: exit status, one message naming the problem, nothing written (each its own output
# name under bad/, so that a file left there names its case; the other refusals of docs/warp.md,
# "Errors", are unit tests: suite warp).
refusals=()
refuse() {
  local name=$1 expected=$2 pattern=$3
  shift 3
  refusals+=("$name|$expected|$pattern|$*")
  run "$name" "$@"
}
refuse no-map 2 "Exactly 1 option from \[--affine,--perspective,--lines\]" "$geri" warp "$a" "$out/bad/no-map.exr"
refuse two-maps 2 "Exactly 1 option from" "$geri" warp "$a" "$out/bad/two-maps.exr" --affine 1,0,0,0,1,0 --lines "$out/shift.json"
refuse short-affine 2 "3 values; expected 6" "$geri" warp "$a" "$out/bad/short-affine.exr" --affine 1,0,0
refuse singular 2 "singular" "$geri" warp "$a" "$out/bad/singular.exr" --affine 1,2,0,2,4,0
refuse one-frame 2 "--frames" "$geri" morph "$a" "$out/b.exr" --lines "$out/shift.json" --frames 1 -o "$out/bad/one-frame.####.exr"
refuse no-pattern 2 "has no frame-number pattern" "$geri" morph "$a" "$out/b.exr" --lines "$out/shift.json" --frames 3 -o "$out/bad/no-pattern.exr"
refuse missing 1 "nothing.exr: image file does not exist" "$geri" warp "$out/nothing.exr" "$out/bad/missing.exr" --affine 1,0,0,0,1,0
refuse zero-line 1 "zero.json: pairs\[0\].to: the line has zero length" "$geri" warp "$a" "$out/bad/zero-line.exr" --lines "$out/zero.json"
refuse sizes 1 "small.exr: its size 20x20 differs from that of .*a.exr (48x32)" \
  "$geri" morph "$a" "$out/small.exr" --lines "$out/shift.json" --frames 2 -o "$out/bad/sizes.####.exr"
refuse opposite 1 "opposite.json: pairs\[0\]: at t = 0.5 the interpolated line has zero length" \
  "$geri" morph "$a" "$out/b.exr" --lines "$out/opposite.json" --frames 3 -o "$out/bad/opposite.####.exr"
wait

for name in id-box shift-affine shift-lines morph; do
  [ "$(status $name)" -eq 0 ] || fail "geri run '$name' failed: $(cat "$out/runs/$name.err")"
done
for r in "${refusals[@]}"; do
  IFS='|' read -r name expected pattern command <<<"$r"
  err=$out/runs/$name.err
  [ "$(status "$name")" -eq "$expected" ] || fail "exit status $(status "$name") (expected $expected) for: $command; $(cat "$err")"
  grep -q -- "$pattern" "$err" || fail "no '$pattern' in the message for: $command; $(cat "$err")"
  [ "$(grep -vc "^Run with --help" "$err")" -eq 1 ] || fail "more than one line of message for: $command; $(cat "$err")"
done
[ -z "$(ls -A "$out/bad")" ] || fail "files written by refused runs (named by case): $(ls -A "$out/bad")"

# 4. The morph's frames.
[ "$(cd "$out/morph" && ls | tr '\n' ' ')" = "m.0000.exr m.0001.exr m.0002.exr " ] ||
  fail "morph frames: $(ls -a "$out/morph" | tr '\n' ' ')"

# 1, 2, 3 and 4's comparisons in one oiiotool: each --diff of the two images on top prints
# PASS or FAILURE, in this order; --info -v lists each file's channels as it is read.
oiiotool --info -v "$a" "$out/id-box.exr" --fail 0 --diff "$out/b.exr" "$out/shift-affine.exr" --diff \
  "$out/b.exr" "$out/shift-lines.exr" --fail 1e-6 --diff "$a" "$out/morph/m.0000.exr" --diff \
  >"$out/compare.txt" 2>&1 || true
verdicts=($(grep -E "^(PASS|FAILURE|WARNING)$" "$out/compare.txt" || true))
what=("identity (box) changed the image" "affine shift is not the shifted copy" "line-pair shift is not the shifted copy"
  "morph frame 0 is not the first image")
[ "${#verdicts[@]}" -eq 4 ] || fail "the comparisons did not run: $(cat "$out/compare.txt")"
for i in 0 1 2 3; do
  [ "${verdicts[$i]}" = PASS ] || fail "${what[$i]}"
done
# 3. Every channel keeps its name.
channels=$(awk -v file="$out/shift-lines.exr" 'index($0, file) == 1 { getline; print; exit }' "$out/compare.txt")
[[ "$channels" == *"R, G, B, A, Z, objectId"* ]] || fail "channels after the warp: $channels"

# 6. No temporaries are left beside the outputs.
leftovers=$(find "$out" -name '.*.tmp*')
[ -z "$leftovers" ] || fail "temporaries left: $leftovers"
echo "warp: all checks passed"
