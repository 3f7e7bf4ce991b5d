# Small programs showing the module at work; scripts/demo runs the main one.
if(GLOBALOPT_HAVE_CONIC)
    add_executable(socp_demo socp_demo.cpp)
    target_link_libraries(socp_demo PRIVATE opencv_globalopt_internal)
endif()

# The dinosaur demo uses only the public API: it links the public library target, not the internal one.
add_executable(triangulate_dinosaur triangulate_dinosaur.cpp)
target_link_libraries(triangulate_dinosaur PRIVATE opencv_globalopt)
target_compile_definitions(triangulate_dinosaur PRIVATE GLOBALOPT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
