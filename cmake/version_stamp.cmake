# Writes the version stamp header at build time (run by the para_version_stamp target on every
# build; configure_file rewrites DST only when its text changes, so an unchanged revision
# recompiles nothing). The revision is `git rev-parse --short=12 HEAD`, with "-dirty" when tracked
# files differ from it, or "unknown" outside a git checkout.
# Inputs: SRC (template), DST (header), REPO (source tree), VERSION (PROJECT_VERSION).
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${REPO}
                OUTPUT_VARIABLE PARA_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
                RESULT_VARIABLE rev_status)
if(NOT rev_status EQUAL 0 OR NOT PARA_GIT_REVISION)
  set(PARA_GIT_REVISION "unknown")
else()
  execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${REPO}
                  OUTPUT_VARIABLE changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(changes)
    string(APPEND PARA_GIT_REVISION "-dirty")
  endif()
endif()
set(PROJECT_VERSION ${VERSION})
configure_file(${SRC} ${DST} @ONLY)
