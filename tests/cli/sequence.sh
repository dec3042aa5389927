#!/usr/bin/env bash
# Sequences from the command line: frames rendered in one run equal the same frames rendered
# alone (every pixel value; the files differ only in their DateTime), and --resume after a
# killed run renders only what is missing.
# Usage: sequence.sh GERI SCENE OUTDIR
set -euo pipefail
geri=$1 scene=$2 out=$3
# Exit 0 when the two images hold the same values in every channel (the largest difference is 0).
same_pixels() { "$geri" diff "$1" "$2" --metric max --threshold 0 >/dev/null; }
rm -rf "$out" && mkdir -p "$out"
small=(--resolution 96x54 --spp 2 -q)

# 1. Frames 4..7 at once, then each alone.
"$geri" render "$scene" "${small[@]}" --frames 4-7 -o "$out/seq/f.####.exr"
for k in 4 5 6 7; do
  "$geri" render "$scene" "${small[@]}" --frame $k -o "$out/alone/f.%04d.exr"
  same_pixels "$out/seq/f.000$k.exr" "$out/alone/f.000$k.exr" || { echo "frame $k differs from its single-frame render"; exit 1; }
done
if same_pixels "$out/seq/f.0004.exr" "$out/seq/f.0005.exr"; then echo "frames 4 and 5 are identical: nothing moved"; exit 1; fi
[ "$(ls "$out/seq" | wc -l)" -eq 4 ] || { echo "expected exactly 4 files in $out/seq"; ls -a "$out/seq"; exit 1; }

# 1b. Frames are written while the next renders: when frame 6's file cannot be written (a folder
# holds its name), the run stops with that error, frames 4 and 5 are complete, and no later frame
# is left behind (frame 7, rendered meanwhile, is not written).
mkdir -p "$out/failing/f.0006.exr"
set +e
"$geri" render "$scene" "${small[@]}" --frames 4-9 -o "$out/failing/f.####.exr" 2>"$out/failing.err"
rc=$?
set -e
[ "$rc" = 1 ] || { echo "a frame that cannot be written: exit $rc, expected 1"; exit 1; }
grep -q "f.0006.exr" "$out/failing.err" || { echo "the error does not name frame 6's file:"; cat "$out/failing.err"; exit 1; }
for k in 4 5; do same_pixels "$out/seq/f.000$k.exr" "$out/failing/f.000$k.exr" || { echo "frame $k incomplete"; exit 1; }; done
[ "$(ls -a "$out/failing" | grep -v -e '^\.\.\?$' | sort | tr '\n' ' ')" = "f.0004.exr f.0005.exr f.0006.exr " ] ||
  { echo "unexpected files after the failed write:"; ls -a "$out/failing"; exit 1; }

# 2. Kill a run of 12 frames once two are written; --resume renders only the rest.
slow=(--resolution 160x90 --spp 16 --threads 1 --frames 0-11 -o "$out/resume/f.####.exr")
"$geri" render "$scene" "${slow[@]}" -q &
pid=$!
for _ in $(seq 1 600); do
  [ -e "$out/resume/f.0001.exr" ] && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.05
done
kill -9 $pid 2>/dev/null || { echo "the run finished before it could be killed; make the frames slower"; exit 1; }
wait $pid 2>/dev/null || true
done_before=$(ls "$out/resume" | grep -c '^f\.[0-9]*\.exr$' || true)
[ "$done_before" -ge 2 ] && [ "$done_before" -lt 12 ] || { echo "expected 2..11 finished frames, got $done_before"; exit 1; }
before=$(cd "$out/resume" && stat -c '%n %Y.%y' f.*.exr)
log=$("$geri" render "$scene" "${slow[@]}" --resume 2>&1)
echo "$log" | grep -q -- "--resume: $done_before of 12 frames are already rendered" || { echo "unexpected log:"; echo "$log"; exit 1; }
rendered=$(echo "$log" | grep -c '^geri: wrote .*\.exr' || true)
[ "$rendered" -eq $((12 - done_before)) ] || { echo "rendered $rendered frames, expected $((12 - done_before))"; exit 1; }
# The frames finished before the kill were not touched.
for f in $(echo "$before" | cut -d' ' -f1); do
  [ "$(cd "$out/resume" && stat -c '%n %Y.%y' "$f")" = "$(echo "$before" | grep "^$f ")" ] || { echo "$f was rewritten"; exit 1; }
done
[ "$(ls "$out/resume" | grep -c '^f\.[0-9]*\.exr$')" -eq 12 ] || { echo "not all 12 frames exist"; exit 1; }
# A resumed frame equals the same frame from an uninterrupted run.
"$geri" render "$scene" --resolution 160x90 --spp 16 -q --frame 11 -o "$out/check.exr"
same_pixels "$out/check.exr" "$out/resume/f.0011.exr" || { echo "resumed frame 11 differs"; exit 1; }
echo "sequence: ok ($done_before frames survived the kill)"
