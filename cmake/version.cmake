# Writes the code version (git describe, "unknown" outside a git checkout) into VERSION_OUT from
# VERSION_IN, at every build rather than only at configure time, so that a run's
# parameters.nml names the commit the binary was built from. configure_file leaves the file
# untouched (and nothing recompiles) while the version is unchanged.
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE ISPH_GIT_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT ISPH_GIT_VERSION)
  set(ISPH_GIT_VERSION "unknown")
endif()
configure_file(${VERSION_IN} ${VERSION_OUT} @ONLY)
