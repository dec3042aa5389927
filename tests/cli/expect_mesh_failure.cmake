# Runs `geri mesh subdivide IN OUT` (or `geri mesh OP IN OUT` with OP given); requires exit
# status 1, exactly one "geri: error:" line matching PATTERN on stderr, and no OUT left behind.
# MAKE=directory or MAKE=symlink-loop first makes IN a directory or a loop of two symbolic links
# (removed afterwards).
if(NOT OP)
  set(OP subdivide)
endif()
file(REMOVE ${OUT})
if(MAKE STREQUAL "directory")
  file(MAKE_DIRECTORY ${IN})
elseif(MAKE STREQUAL "symlink-loop")
  file(REMOVE ${IN} ${IN}.other)
  file(CREATE_LINK ${IN}.other ${IN} SYMBOLIC)
  file(CREATE_LINK ${IN} ${IN}.other SYMBOLIC)
endif()
execute_process(COMMAND ${GERI} mesh ${OP} ${IN} ${OUT} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out
                TIMEOUT 60)
if(MAKE)
  file(REMOVE_RECURSE ${IN} ${IN}.other)
endif()
include(${CMAKE_CURRENT_LIST_DIR}/check_failure.cmake)
geri_check_failure("${rc}" "${err}" ${OUT})
