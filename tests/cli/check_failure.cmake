# Shared by the expect_*failure scripts: after a geri run that must fail on bad input, requires
# exit status 1 (0 would accept the input; anything else is a crash or a signal), exactly one
# "geri: error:" line matching PATTERN on stderr, and no file left at OUTPUT.
function(geri_check_failure rc err output)
  if(NOT rc EQUAL 1)
    message(FATAL_ERROR "geri exited with '${rc}' (expected 1; 0 would accept bad input, others mean a crash or signal):\n${err}")
  endif()
  if(NOT err MATCHES "${PATTERN}")
    message(FATAL_ERROR "stderr does not match '${PATTERN}':\n${err}")
  endif()
  string(REGEX MATCHALL "geri: error:" errors "${err}")
  list(LENGTH errors count)
  if(NOT count EQUAL 1)
    message(FATAL_ERROR "expected exactly one error message, got ${count}:\n${err}")
  endif()
  if(EXISTS ${output})
    message(FATAL_ERROR "geri failed but left ${output} behind")
  endif()
endfunction()
