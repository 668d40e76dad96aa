# Optional SuiteSparse (Debian: libsuitesparse-dev). Provides SuiteSparse::CHOLMOD and SuiteSparse::UMFPACK.
# dyra does not link it by default: every matrix in the per-sample loop is dense and at most 48x48
# (see README, "Why SuiteSparse is not linked").
find_path(SuiteSparse_INCLUDE_DIR NAMES cholmod.h PATH_SUFFIXES suitesparse)
find_library(SuiteSparse_CHOLMOD_LIBRARY NAMES cholmod)
find_library(SuiteSparse_UMFPACK_LIBRARY NAMES umfpack)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(SuiteSparse REQUIRED_VARS SuiteSparse_INCLUDE_DIR SuiteSparse_CHOLMOD_LIBRARY
                                  SuiteSparse_UMFPACK_LIBRARY)
if(SuiteSparse_FOUND)
  foreach(component CHOLMOD UMFPACK)
    if(NOT TARGET SuiteSparse::${component})
      add_library(SuiteSparse::${component} UNKNOWN IMPORTED)
      set_target_properties(SuiteSparse::${component} PROPERTIES
        IMPORTED_LOCATION ${SuiteSparse_${component}_LIBRARY}
        INTERFACE_INCLUDE_DIRECTORIES ${SuiteSparse_INCLUDE_DIR})
    endif()
  endforeach()
endif()
