#!/usr/bin/env bash
# SIGINT/SIGTERM at random moments of a sequence: the render stops with 128 + the signal, every
# frame file present is complete and equal to the frame rendered alone, no temporary is left, and
# --resume finishes the set. A SIGKILL's leftover temporary is cleaned up by --resume.
# Usage: interrupt.sh GERI SCENE OUTDIR
set -euo pipefail
geri=$1 scene=$2 out=$3
rm -rf "$out" && mkdir -p "$out"
base=(--resolution 128x72 --spp 8 --threads 1 -q)
args=("${base[@]}" --frames 0-5)
same_pixels() { "$geri" diff "$1" "$2" --metric max --threshold 0 >/dev/null; }

# The frames rendered alone, once.
for k in 0 1 2 3 4 5; do "$geri" render "$scene" "${base[@]}" --frame $k -o "$out/alone/f.####.exr"; done

RANDOM=7  # the same "random" moments on every run
for round in 1 2 3 4 5 6; do
  dir="$out/round$round"
  sig=$([ $((round % 2)) -eq 0 ] && echo INT || echo TERM)
  "$geri" render "$scene" "${args[@]}" -o "$dir/f.####.exr" &
  pid=$!
  sleep "0.$((RANDOM % 9 + 1))"
  kill -$sig $pid 2>/dev/null || true
  rc=0; wait $pid || rc=$?
  expected=$([ $sig = INT ] && echo 130 || echo 143)
  [ $rc -eq 0 ] || [ $rc -eq $expected ] || { echo "round $round: exit $rc after SIG$sig, expected $expected (or 0)"; exit 1; }
  if ls -A "$dir" 2>/dev/null | grep -q '^\.'; then echo "round $round: temporary left: $(ls -A "$dir")"; exit 1; fi
  for f in "$dir"/f.*.exr; do
    [ -e "$f" ] || continue
    same_pixels "$out/alone/$(basename "$f")" "$f" || { echo "round $round: $f is not the complete frame"; exit 1; }
  done
  "$geri" render "$scene" "${args[@]}" -o "$dir/f.####.exr" --resume
  [ "$(ls "$dir" | grep -c '^f\.[0-9]*\.exr$')" -eq 6 ] || { echo "round $round: --resume left frames missing"; exit 1; }
  echo "round $round: SIG$sig, exit $rc, resumed"
done

# SIGKILL cannot be caught: a temporary may stay, and --resume removes it.
dir="$out/killed"
mkdir -p "$dir"
sleep 300 & dead=$!; kill -9 $dead; wait $dead 2>/dev/null || true  # a pid that is surely gone
touch "$dir/.f.0003.tmp$dead.exr"
"$geri" render "$scene" "${args[@]}" -o "$dir/f.####.exr" --resume
if ls -A "$dir" | grep -q '^\.'; then echo "a stale temporary survived --resume"; exit 1; fi
echo "interrupt: ok"
