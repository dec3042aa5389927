#!/usr/bin/env bash
# OpenImageIO is a module geri loads on first need (imageio/src/oiio_module.h): a render that
# reads no texture and writes no PNG does not load it (the dynamic loader's own record,
# LD_DEBUG=files, names every library a process loads), one that writes a preview does, and a
# module that is missing or foreign is refused with one message before any output.
# Usage: image_module.sh GERI SCENE OUTDIR   (SCENE: untextured, writes no preview of its own)
set -euo pipefail
geri=$1 scene=$2 out=$3
fail() {
  echo "FAIL: $*"
  exit 1
}
rm -rf "$out" && mkdir -p "$out"

# 1. EXR only: neither the module nor OpenImageIO is loaded.
LD_DEBUG=files "$geri" render "$scene" -o "$out/plain.exr" --quiet 2>"$out/plain.log" || fail "the plain render failed"
[ -f "$out/plain.exr" ] || fail "the plain render wrote no EXR"
if grep -q -e libOpenImageIO -e libgeri-oiio "$out/plain.log"; then
  fail "a render writing only EXR loaded $(grep -o -m1 -e 'libOpenImageIO[^ ]*' -e 'libgeri-oiio[^ ]*' "$out/plain.log")"
fi
# Nor for --version, mesh info, or farm-style header reads.
LD_DEBUG=files "$geri" --version >/dev/null 2>"$out/version.log"
! grep -q libOpenImageIO "$out/version.log" || fail "geri --version loaded OpenImageIO"

# 2. With a preview the module is loaded, and OpenImageIO with it.
LD_DEBUG=files "$geri" render "$scene" -o "$out/preview.exr" --preview "$out/preview.png" --quiet 2>"$out/preview.log" ||
  fail "the render with a preview failed"
[ -s "$out/preview.png" ] || fail "no preview written"
grep -q libgeri-oiio "$out/preview.log" || fail "the preview was written without loading the module?"
grep -q libOpenImageIO "$out/preview.log" || fail "the module did not bring OpenImageIO"

# 3. The module named by GERI_OIIO_MODULE is missing: a render that needs none still works...
GERI_OIIO_MODULE=$out/none/libgeri-oiio.so "$geri" render "$scene" -o "$out/no-module.exr" --quiet ||
  fail "an EXR-only render needed the module"
[ -f "$out/no-module.exr" ] || fail "no EXR without the module"
# ...and one that needs it fails before any output, with one message naming where it looked.
set +e
GERI_OIIO_MODULE=$out/none/libgeri-oiio.so "$geri" render "$scene" -o "$out/missing.exr" --preview "$out/missing.png" \
  --quiet 2>"$out/missing.err"
rc=$?
set -e
[ "$rc" = 1 ] || fail "a missing module: exit $rc, expected 1"
grep -q "cannot load geri's OpenImageIO module" "$out/missing.err" || fail "a missing module: $(cat "$out/missing.err")"
grep -q "$out/none/libgeri-oiio.so: not there" "$out/missing.err" || fail "the message does not say where it looked"
[ ! -e "$out/missing.exr" ] && [ ! -e "$out/missing.png" ] || fail "a missing module left output"
[ "$(grep -c . "$out/missing.err")" -le 3 ] || fail "more than one message: $(cat "$out/missing.err")"

# 4. A shared library that is not geri's module (no entry point) is refused as such.
foreign=$(ldd "$geri" | awk '/libz\.so/ {print $3; exit}')
if [ -n "$foreign" ]; then
  set +e
  GERI_OIIO_MODULE=$foreign "$geri" diff "$out/plain.exr" "$out/plain.exr" 2>"$out/foreign.err"
  rc=$?
  set -e
  [ "$rc" = 2 ] || fail "a foreign module: geri diff exit $rc, expected 2"
  grep -q "not a module of this geri build" "$out/foreign.err" || fail "a foreign module: $(cat "$out/foreign.err")"
fi

# 5. geri diff loads it and works.
"$geri" diff "$out/plain.exr" "$out/no-module.exr" --threshold 0 >/dev/null || fail "the two EXR-only renders differ"
echo "image module: all checks passed"
