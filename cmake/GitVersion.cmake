# Script mode (cmake -P), run on every build of `tofnav`: writes OUT from IN with the source
# tree's current commit as TOFNAV_GIT_HASH. configure_file leaves OUT untouched when nothing
# changed, so only a new commit recompiles what includes it.
execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse --short HEAD
                OUTPUT_VARIABLE TOFNAV_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT TOFNAV_GIT_HASH)
  set(TOFNAV_GIT_HASH "unknown")
endif()
execute_process(COMMAND git -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
                OUTPUT_VARIABLE dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(dirty)
  string(APPEND TOFNAV_GIT_HASH "-modified")
endif()
configure_file("${IN}" "${OUT}" @ONLY)
