# The Python extension globalopt._globalopt. In the build tree, build/python/globalopt/ is an
# importable package (the .py files are copied next to the extension), so tests run with
# PYTHONPATH=build/python. For `pip install .`, scikit-build-core installs the extension into
# the package that pyproject.toml's wheel.packages copies.

set(_binding_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/module.cpp
                     ${CMAKE_CURRENT_SOURCE_DIR}/src/errors.cpp
                     ${CMAKE_CURRENT_SOURCE_DIR}/src/convert.cpp
                     ${CMAKE_CURRENT_SOURCE_DIR}/src/params.cpp
                     ${CMAKE_CURRENT_SOURCE_DIR}/src/triangulation.cpp
                     ${CMAKE_CURRENT_SOURCE_DIR}/src/mat_convert.cpp
                     ${CMAKE_CURRENT_SOURCE_DIR}/src/projection.cpp)
if(GLOBALOPT_HAVE_CONIC)
    list(APPEND _binding_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/conic.cpp
                                 ${CMAKE_CURRENT_SOURCE_DIR}/src/conic_cbf.cpp)
endif()

pybind11_add_module(_globalopt MODULE ${_binding_sources})
target_link_libraries(_globalopt PRIVATE opencv_globalopt_internal)
if(GLOBALOPT_HAVE_CONIC)
    target_compile_definitions(_globalopt PRIVATE GLOBALOPT_HAVE_CONIC=1)
endif()
target_compile_definitions(_globalopt PRIVATE GLOBALOPT_VERSION="${PROJECT_VERSION}")

set(_package_dir ${CMAKE_BINARY_DIR}/python/globalopt)
set_target_properties(_globalopt PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_package_dir})

# Copy the pure-Python part at build time (not configure time), so edits are picked up by a build.
file(GLOB _py_files CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/globalopt/*.py ${CMAKE_CURRENT_SOURCE_DIR}/globalopt/*.pyi
     ${CMAKE_CURRENT_SOURCE_DIR}/globalopt/py.typed)
set(_py_copies)
foreach(_src ${_py_files})
    get_filename_component(_name ${_src} NAME)
    add_custom_command(OUTPUT ${_package_dir}/${_name}
                       COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_src} ${_package_dir}/${_name}
                       DEPENDS ${_src} VERBATIM)
    list(APPEND _py_copies ${_package_dir}/${_name})
endforeach()
add_custom_target(globalopt_python_files ALL DEPENDS ${_py_copies})
add_dependencies(_globalopt globalopt_python_files)

if(SKBUILD)
    install(TARGETS _globalopt LIBRARY DESTINATION globalopt)
endif()
