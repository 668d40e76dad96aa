# Writes OUT from IN with the git revision of SOURCE_DIR, at every build (not only at configure), so
# the version every output records names the commit the binary was built from. The file is rewritten
# only when the text changes, so an unchanged revision rebuilds nothing.
execute_process(COMMAND git describe --always --dirty --abbrev=12
                WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE DYRA_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT DYRA_GIT_REVISION)
  set(DYRA_GIT_REVISION "unknown")
endif()
configure_file(${IN} ${OUT} @ONLY)
