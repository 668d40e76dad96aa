# import dyra: from the build tree (build/python/) and from the install (lib/python3/dist-packages).
# NO_EXTRAS: no LTO (the modules it links are not LTO objects) and no stripping.
pybind11_add_module(dyra_python NO_EXTRAS module.cpp bindings.cpp config_bindings.cpp analysis_bindings.cpp
                    robot_bindings.cpp)
set_target_properties(dyra_python PROPERTIES OUTPUT_NAME dyra LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(dyra_python PRIVATE dyra)
target_compile_options(dyra_python PRIVATE -Wall -Wextra)
set(DYRA_PYTHON_INSTALL_DIR "lib/python3/dist-packages"
    CACHE PATH "where cmake --install puts the dyra Python module")
install(TARGETS dyra_python LIBRARY DESTINATION ${DYRA_PYTHON_INSTALL_DIR})
