# Runs `geri render SCENE -o OUT.exr ARGS`; requires a non-zero exit, a single "geri: error:"
# line matching PATTERN on stderr, no crash, and no output file.
file(REMOVE ${OUT}.exr)
set(args ${ARGS})
execute_process(COMMAND ${GERI} render ${SCENE} -o ${OUT}.exr --quiet ${args}
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
include(${CMAKE_CURRENT_LIST_DIR}/check_failure.cmake)
geri_check_failure("${rc}" "${err}" ${OUT}.exr)
