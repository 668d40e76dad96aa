# SLICOT (Debian: libslicot-dev), used only as a test and benchmark oracle for H-infinity norms.
find_library(SLICOT_LIBRARY NAMES slicot)
find_package(LAPACK)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(SLICOT REQUIRED_VARS SLICOT_LIBRARY LAPACK_FOUND)
if(SLICOT_FOUND AND NOT TARGET SLICOT::SLICOT)
  add_library(SLICOT::SLICOT INTERFACE IMPORTED)
  set_target_properties(SLICOT::SLICOT PROPERTIES
    INTERFACE_LINK_LIBRARIES "${SLICOT_LIBRARY};${LAPACK_LIBRARIES};gfortran")
endif()
