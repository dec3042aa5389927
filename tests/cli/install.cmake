# `cmake --install` into a fresh prefix: the binary runs from there, the man page is a roff page
# with every subcommand, and the README (with docs/ beside it, so its links hold) and the licence
# are in share/doc/geri; the OpenImageIO module is installed and the installed binary loads that
# copy (not the build tree's) to write a preview.
#   cmake -DBUILD=build-dir -DPREFIX=install-dir -DSCENE=small-scene.json -P install.cmake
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
file(GLOB_RECURSE module ${PREFIX}/lib*/libgeri-oiio.so)
if(NOT module)
  message(FATAL_ERROR "not installed: the OpenImageIO module libgeri-oiio.so")
endif()
# LD_DEBUG=files: the dynamic loader names each library it loads, and from where.
execute_process(COMMAND ${CMAKE_COMMAND} -E env LD_DEBUG=files ${PREFIX}/bin/geri render ${SCENE}
                        -o ${PREFIX}/check.exr --preview ${PREFIX}/check.png --resolution 32x18 --quiet
                RESULT_VARIABLE rc ERROR_VARIABLE loads)
if(NOT rc EQUAL 0 OR NOT EXISTS ${PREFIX}/check.png)
  message(FATAL_ERROR "the installed geri did not write a preview (exit ${rc})")
endif()
string(FIND "${loads}" "file=${module} " at)
if(at EQUAL -1)
  message(FATAL_ERROR "the installed geri did not load the installed module ${module}")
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
