# Command-line tests: real invocations of the `geri` binary.
set(GERI_BIN $<TARGET_FILE:geri>)
set(CLI_OUT ${CMAKE_CURRENT_BINARY_DIR}/cli)
file(MAKE_DIRECTORY ${CLI_OUT})

add_test(NAME cli.version COMMAND geri --version)
set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "geri ${PROJECT_VERSION}" LABELS cli)

# cmake --install: binary, man page, README, licence and docs (cli/install.cmake). Not in the
# sanitized or fuzzing builds, which write no man page.
if(NOT GERI_SANITIZE AND NOT GERI_FUZZ)
  add_test(NAME cli.install COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DPREFIX=${CLI_OUT}/install
                                    -DSCENE=${CMAKE_CURRENT_SOURCE_DIR}/render/scenes/point_light.json
                                    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/install.cmake)
  set_tests_properties(cli.install PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "install: all checks passed")
endif()

add_test(NAME cli.help COMMAND geri render --help)
set_tests_properties(cli.help PROPERTIES PASS_REGULAR_EXPRESSION "--spp" LABELS cli)

# Renders that must succeed and produce their files.
function(geri_cli_render name scene)
  add_test(NAME cli.render.${name}
    COMMAND ${CMAKE_COMMAND} -DGERI=$<TARGET_FILE:geri> -DSCENE=${scene} -DOUT=${CLI_OUT}/${name}
            "-DARGS=${ARGN}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_render.cmake)
  set_tests_properties(cli.render.${name} PROPERTIES LABELS cli)
endfunction()
geri_cli_render(showcase ${CMAKE_SOURCE_DIR}/scenes/showcase.json --resolution 96x54 --spp 2)
geri_cli_render(cornell ${CMAKE_SOURCE_DIR}/scenes/spheres.json --resolution 64x48 --spp 1 --threads 1)
geri_cli_render(teapot ${CMAKE_SOURCE_DIR}/scenes/teapot.json --resolution 64x48 --spp 1)
geri_cli_render(reconstruct ${CMAKE_SOURCE_DIR}/scenes/reconstruct.json --resolution 64x32 --spp 1)

# Bad input: non-zero exit, one message matching the pattern, and no output file.
function(geri_cli_bad name scene pattern)
  add_test(NAME cli.bad.${name}
    COMMAND ${CMAKE_COMMAND} -DGERI=$<TARGET_FILE:geri> -DSCENE=${scene} -DOUT=${CLI_OUT}/bad-${name}
            "-DPATTERN=${pattern}" "-DARGS=${ARGN}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_failure.cmake)
  set_tests_properties(cli.bad.${name} PROPERTIES LABELS cli)
endfunction()
set(BAD ${CMAKE_CURRENT_SOURCE_DIR}/data/bad-scenes)
geri_cli_bad(missing-file ${BAD}/does-not-exist.json "does-not-exist.json: file does not exist")
geri_cli_bad(syntax ${BAD}/syntax.json "syntax.json:4:[0-9]+: invalid JSON")
geri_cli_bad(unknown-key ${BAD}/unknown-key.json "unknown-key.json:3:5: render.widht: unknown key .widht. \\(did you mean .width.\\?\\)")
geri_cli_bad(missing-mesh ${BAD}/missing-mesh.json "no-such-mesh.off")
geri_cli_bad(bad-indices ${BAD}/bad-indices.json "out-of-range.off:8: face 1: vertex index 7 is out of range.*objects\\[0\\].mesh")
geri_cli_bad(zero-width ${BAD}/zero-width.json "render.width: value 0 is out of range")
geri_cli_bad(bad-texture ${BAD}/bad-texture.json "not-an-image.png.*cannot read texture image")
geri_cli_bad(bad-displacement ${BAD}/bad-displacement.json "bad-displacement.json:5:[0-9]+: objects\\[0\\].geometry\\[0\\].texture: cannot read displacement texture")

# geri diff: exit 0 within the threshold, 1 beyond, 2 on an error.
set(REF ${CMAKE_SOURCE_DIR}/tests/references)
function(geri_cli_diff name expected pattern)
  add_test(NAME cli.diff.${name}
    COMMAND ${CMAKE_COMMAND} -DGERI=$<TARGET_FILE:geri> -DEXPECTED=${expected} "-DPATTERN=${pattern}"
            -DOUT=${CLI_OUT}/diff-${name} "-DARGS=${ARGN}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_diff.cmake)
  set_tests_properties(cli.diff.${name} PROPERTIES LABELS cli)
endfunction()
geri_cli_diff(identical 0 "flip = 0, threshold 0: pass" ${REF}/point_light.exr ${REF}/point_light.exr --threshold 0)
geri_cli_diff(differs 1 "flip = 0[.][0-9]+, threshold 0.01: FAIL" ${REF}/point_light.exr ${REF}/spot_light.exr --threshold 0.01)
geri_cli_diff(psnr-passes 0 "psnr = [0-9.]+, threshold 5: pass" ${REF}/point_light.exr ${REF}/spot_light.exr --metric psnr --threshold 5)
geri_cli_diff(json 0 "\"metric\": \"rmse\"" ${REF}/aovs.exr ${REF}/aovs.exr --json --metric rmse --channels Z,objectId)
geri_cli_diff(heat-map 0 "FLIP" ${REF}/point_light.exr ${REF}/directional_light.exr --diff-out ${CLI_OUT}/diff-heat.png)
geri_cli_diff(size-mismatch 2 "sizes differ: 160x90 and 240x135" ${REF}/aovs.exr ${REF}/point_light.exr)
geri_cli_diff(missing-channel 2 "channel \"Z\" is missing from the first image, which has: R G B A" ${REF}/point_light.exr ${REF}/point_light.exr --channels Z)
geri_cli_diff(unreadable 2 "nothing.exr: file does not exist" ${REF}/point_light.exr ${REF}/nothing.exr)
geri_cli_diff(not-an-image 2 "checks.txt: cannot read image" ${REF}/point_light.exr ${REF}/checks.txt)
geri_cli_diff(bad-metric 2 "metric" ${REF}/point_light.exr ${REF}/point_light.exr --metric ssim)

# geri mesh: info and ops on files, and their bad input.
set(MESHES ${CMAKE_CURRENT_SOURCE_DIR}/data/meshes)
add_test(NAME cli.mesh.info COMMAND geri mesh info ${MESHES}/bunny.off)
set_tests_properties(cli.mesh.info PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "3485 vertices, 6966 faces.*no defects.*Euler characteristic 2, genus 0")
add_test(NAME cli.mesh.info-json COMMAND geri mesh info ${CMAKE_CURRENT_SOURCE_DIR}/render/meshes/dice.obj --json)
set_tests_properties(cli.mesh.info-json PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "\"quads\": 6")
add_test(NAME cli.mesh.subdivide
  COMMAND ${CMAKE_COMMAND} -DGERI=$<TARGET_FILE:geri> -DIN=${MESHES}/bunny.off -DOUT=${CLI_OUT}/bunny-loop2.ply
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_mesh_op.cmake)
set_tests_properties(cli.mesh.subdivide PROPERTIES LABELS cli)
add_test(NAME cli.mesh.stl
  COMMAND ${CMAKE_COMMAND} -DGERI=$<TARGET_FILE:geri> -DIN=${MESHES}/bunny.off -DOUT=${CLI_OUT}/bunny-loop1
          -DVERTICES=13934 -DFACES=27864 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_mesh_stl.cmake)
set_tests_properties(cli.mesh.stl PROPERTIES LABELS cli)
function(geri_cli_mesh_bad name pattern)
  add_test(NAME cli.mesh.bad.${name} COMMAND geri mesh ${ARGN})
  set_tests_properties(cli.mesh.bad.${name} PROPERTIES LABELS cli WILL_FAIL FALSE PASS_REGULAR_EXPRESSION "${pattern}")
endfunction()
geri_cli_mesh_bad(levels "levels: value 9 is out of range; expected 1 to 8"
                  subdivide ${MESHES}/bunny.off ${CLI_OUT}/never.ply --levels 9)
geri_cli_mesh_bad(scheme "unknown scheme \"lop\" \\(did you mean \"loop\"\\?\\)"
                  subdivide ${MESHES}/bunny.off ${CLI_OUT}/never.ply --scheme lop)
geri_cli_mesh_bad(loop-on-quads "triangle"
                  subdivide ${CMAKE_CURRENT_SOURCE_DIR}/render/meshes/dice.obj ${CLI_OUT}/never.ply --scheme loop)
geri_cli_mesh_bad(missing "nothing.off: mesh file does not exist" info ${MESHES}/nothing.off)
add_test(NAME cli.mesh.compare-self COMMAND geri mesh compare ${MESHES}/bunny.off ${MESHES}/bunny.off --samples 2000)
set_tests_properties(cli.mesh.compare-self PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "Hausdorff \\(symmetric\\) +(0|[0-9.]+e-1[0-9])\n")
add_test(NAME cli.mesh.simplify COMMAND geri mesh simplify ${MESHES}/fandisk.off ${CLI_OUT}/fandisk-700.ply --target-faces 700)
set_tests_properties(cli.mesh.simplify PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "simplify \\(qem, 700 faces\\): 14454 -> 700 faces")
geri_cli_mesh_bad(simplify-two-targets "exactly one of"
                  simplify ${MESHES}/bunny.off ${CLI_OUT}/never.ply --ratio 0.5 --target-faces 10)
geri_cli_mesh_bad(compare-missing "nothing.off: mesh file does not exist" compare ${MESHES}/bunny.off ${MESHES}/nothing.off)
add_test(NAME cli.mesh.curvature COMMAND geri mesh curvature ${MESHES}/bunny.off ${CLI_OUT}/bunny-curvature.ply --affine)
set_tests_properties(cli.mesh.curvature PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "curvature \\(fit, 2-ring, affine\\): 6966 -> 6966 faces")
geri_cli_mesh_bad(curvature-to-obj "bunny.obj: per-vertex attributes \\(mean_curvature, ...\\) can only be written to PLY"
                  curvature ${MESHES}/bunny.off ${CLI_OUT}/bunny.obj)
geri_cli_mesh_bad(curvature-rings "rings: value 3 is out of range; expected 1 to 2"
                  curvature ${MESHES}/bunny.off ${CLI_OUT}/never.ply --rings 3)
geri_cli_bad(unwritable-legend ${BAD}/unwritable-legend.json "legend.png")

# geri mesh reconstruct: a surface from the shipped bunny cloud, and clouds it refuses (exit 1,
# one message, no output).
set(CLOUDS ${CMAKE_SOURCE_DIR}/scenes/points)
add_test(NAME cli.mesh.reconstruct COMMAND geri mesh reconstruct ${CLOUDS}/bunny-cloud.ply ${CLI_OUT}/bunny-wrapped.ply
                                           --levels 3 --target-faces 1000)
set_tests_properties(cli.mesh.reconstruct PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION
  "reconstruct \\(loop, 3 levels, 1000 faces\\): 4000 points -> 1000 faces.*cloud to surface max [0-9.e-]+, RMS")
function(geri_cli_reconstruct_bad name in pattern)
  add_test(NAME cli.mesh.reconstruct-bad.${name}
    COMMAND ${CMAKE_COMMAND} -DGERI=$<TARGET_FILE:geri> -DOP=reconstruct -DIN=${in} -DOUT=${CLI_OUT}/never-${name}.ply
            "-DPATTERN=${pattern}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_mesh_failure.cmake)
  set_tests_properties(cli.mesh.reconstruct-bad.${name} PROPERTIES LABELS cli)
endfunction()
geri_cli_reconstruct_bad(empty ${CMAKE_CURRENT_SOURCE_DIR}/data/hostile/empty.ply
                         "empty.ply: vertex element: the file holds no points; expected a point cloud")
geri_cli_reconstruct_bad(nan ${CMAKE_CURRENT_SOURCE_DIR}/data/hostile/nan-vertex.ply "nan-vertex.ply: vertex 5: property 'y' is NaN")
geri_cli_reconstruct_bad(mesh-format ${MESHES}/bunny.off "bunny.off: unsupported point cloud file extension '.off'")
geri_cli_mesh_bad(reconstruct-scheme "--scheme: unknown scheme \"butterfly\"; expected one of \"catmull-clark\", \"loop\""
                  reconstruct ${CLOUDS}/bunny-cloud.ply ${CLI_OUT}/never.ply --scheme butterfly)

# Animation sequences: bit-identical frames however the range is split, and --resume.
add_test(NAME cli.command-line COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/command_line.sh $<TARGET_FILE:geri>
  ${CMAKE_SOURCE_DIR}/tests/farm/scene.json ${CLI_OUT}/command-line)
set_tests_properties(cli.command-line PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "command line: all checks passed")
add_test(NAME cli.sequence COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sequence.sh $<TARGET_FILE:geri>
                                   ${CMAKE_SOURCE_DIR}/scenes/turntable.json ${CLI_OUT}/sequence)
set_tests_properties(cli.sequence PROPERTIES LABELS cli)
geri_cli_bad(frames-without-pattern ${CMAKE_SOURCE_DIR}/scenes/turntable.json
  "bad-frames-without-pattern.exr\" has no frame-number pattern, but 3 frames are to be rendered; put #### \\(or %04d\\) in the file name"
  --frames 1-3)
# Bad option values (--frames 9-3, --resolution 0x10) are usage errors, exit 2: cli/command_line.sh.

# Interrupted sequences and sample values that would not be finite.
add_test(NAME cli.interrupt COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/interrupt.sh $<TARGET_FILE:geri>
                                    ${CMAKE_SOURCE_DIR}/scenes/turntable.json ${CLI_OUT}/interrupt)
set_tests_properties(cli.interrupt PROPERTIES LABELS cli)
add_test(NAME cli.nonfinite-warns COMMAND geri render ${BAD}/nonfinite.json -o ${CLI_OUT}/nonfinite.exr)
set_tests_properties(cli.nonfinite-warns PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION
  "geri: warning: [0-9]+ samples of frame 0 gave NaN or infinite radiance \\(the first at pixel [0-9]+, [0-9]+\\); they are left out of their pixels")
geri_cli_bad(nonfinite-strict ${BAD}/nonfinite.json "samples of frame 0 gave NaN or infinite radiance.*--strict refuses the frame" --strict)
geri_cli_bad(too-subdivided ${BAD}/too-subdivided.json "7 levels of subdivision would make about 1.14e[+]08 faces from 6966; at most 33554432")

# Hostile mesh files (tests/data/hostile, and paths made at test time): `geri mesh subdivide`
# must exit 1 with one message naming the file and the problem, and write nothing.
set(HOSTILE ${CMAKE_CURRENT_SOURCE_DIR}/data/hostile)
function(geri_cli_mesh_hostile name in pattern)
  add_test(NAME cli.mesh.hostile.${name}
    COMMAND ${CMAKE_COMMAND} -DGERI=$<TARGET_FILE:geri> -DIN=${in} -DOUT=${CLI_OUT}/hostile-${name}.ply
            "-DPATTERN=${pattern}" "-DMAKE=${ARGN}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_mesh_failure.cmake)
  set_tests_properties(cli.mesh.hostile.${name} PROPERTIES LABELS cli)
endfunction()
geri_cli_mesh_hostile(truncated-obj ${HOSTILE}/truncated.obj "truncated.obj:6: f statement: face has 2 vertices")
geri_cli_mesh_hostile(truncated-ply ${HOSTILE}/truncated-binary.ply "truncated-binary.ply: face 4: .*truncated")
geri_cli_mesh_hostile(truncated-glb ${HOSTILE}/truncated.glb "truncated.glb: the GLB header declares 588 bytes but the file has 568")
geri_cli_mesh_hostile(lying-ply ${HOSTILE}/lying-vertex-count.ply "lying-vertex-count.ply:3: header: 1000000000000 vertices")
geri_cli_mesh_hostile(chunk-past-end ${HOSTILE}/chunk-past-end.glb "chunk-past-end.glb: BIN chunk at byte 536 claims 1000000 bytes")
geri_cli_mesh_hostile(index-gltf ${HOSTILE}/index-out-of-range.gltf "index-out-of-range.gltf: accessor 1: index 5 .*out of range")
geri_cli_mesh_hostile(nan-obj ${HOSTILE}/nan-vertex.obj "nan-vertex.obj:3: v statement: \"nan\" is not a finite number")
geri_cli_mesh_hostile(empty-ply ${HOSTILE}/empty.ply "empty.ply: the file holds no faces")
geri_cli_mesh_hostile(non-manifold ${HOSTILE}/non-manifold.obj "non-manifold.obj.*non-manifold")
geri_cli_mesh_hostile(utf16-gltf ${HOSTILE}/utf16.gltf "utf16.gltf: the file is UTF-16")
geri_cli_mesh_hostile(garbage-obj ${HOSTILE}/garbage.obj "garbage.obj:1: the file holds a NUL byte")
geri_cli_mesh_hostile(missing ${HOSTILE}/nothing.ply "nothing.ply: mesh file does not exist")
geri_cli_mesh_hostile(directory ${CLI_OUT}/hostile-folder.ply "hostile-folder.ply: is a directory" directory)
geri_cli_mesh_hostile(symlink-loop ${CLI_OUT}/hostile-loop.ply "hostile-loop.ply: cannot access the mesh file: Too many levels of symbolic links" symlink-loop)

# The scene JSON Schema (docs/scene.schema.json) against every scene in the tree and those the unit tests load.
add_test(NAME cli.scene-schema COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/scene_schema.sh ${CMAKE_SOURCE_DIR}/tools/check-scene-schema
                                       ${CMAKE_SOURCE_DIR} $<TARGET_FILE:geri_tests> $<TARGET_FILE:geri> ${CLI_OUT}/scene-schema)
set_tests_properties(cli.scene-schema PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "scene schema: all checks passed")

# geri warp and geri morph: identity maps, whole-pixel shifts, channels kept, morph frames, and
# bad input refused (exit 2 for usage, 1 for bad files, nothing written).
add_test(NAME cli.warp COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/warp.sh $<TARGET_FILE:geri> ${CLI_OUT}/warp)
set_tests_properties(cli.warp PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "warp: all checks passed")

# OpenImageIO is loaded on first need only: not by an EXR-only render or --version, by one with
# a preview; a missing or foreign module is refused with one message before any output.
add_test(NAME cli.image-module COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/image_module.sh $<TARGET_FILE:geri>
                                       ${CMAKE_CURRENT_SOURCE_DIR}/render/scenes/point_light.json ${CLI_OUT}/image-module)
set_tests_properties(cli.image-module PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "image module: all checks passed")
