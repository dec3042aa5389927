# `cmake --install` into a fresh prefix: the binary runs from there, the man page is a roff page
# with every subcommand, and the README (with docs/ beside it, so its links hold) and the licence
# are in share/doc/geri.
#   cmake -DBUILD=build-dir -DPREFIX=install-dir -P install.cmake
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${PREFIX} RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install exited ${rc}")
endif()
foreach(f bin/geri share/man/man1/geri.1 share/doc/geri/README.md share/doc/geri/LICENSE
          share/doc/geri/docs/scene-format.md share/doc/geri/docs/mesh-formats.md)
  if(NOT EXISTS ${PREFIX}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
execute_process(COMMAND ${PREFIX}/bin/geri --version OUTPUT_VARIABLE version RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT version MATCHES "^geri [0-9]+\\.[0-9]+\\.[0-9]+\n")
  message(FATAL_ERROR "the installed geri --version: '${version}' (exit ${rc})")
endif()
file(READ ${PREFIX}/share/man/man1/geri.1 page)
foreach(expected "^\\.\\\\\" DO NOT MODIFY THIS FILE" "\n\\.TH GERI \"1\"" "\n\\.SH COMMANDS\n"
                 "\n\\.SS geri render\n" "\n\\.SS geri mesh reconstruct\n" "--frames")
  if(NOT page MATCHES "${expected}")
    message(FATAL_ERROR "the man page lacks '${expected}'")
  endif()
endforeach()
# Every README link into docs/ resolves in the installed tree.
file(READ ${PREFIX}/share/doc/geri/README.md readme)
# (No brackets in the pattern: a CMake list item with one is not split at its semicolons.)
string(REGEX MATCHALL "\\(docs/[a-z-]+\\.md" links "${readme}")
foreach(link ${links})
  string(SUBSTRING "${link}" 1 -1 path)
  if(NOT EXISTS ${PREFIX}/share/doc/geri/${path})
    message(FATAL_ERROR "the installed README links ${path}, which is not installed")
  endif()
endforeach()
message("install: all checks passed")
