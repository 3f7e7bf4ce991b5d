# The opencv_globalopt library and its GoogleTest suite.
# Sources are globbed (CONFIGURE_DEPENDS) so a new file under src/ or test/ is picked up by
# the next build without touching this file.

file(GLOB_RECURSE GLOBALOPT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
file(GLOB_RECURSE GLOBALOPT_HEADERS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/include/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/src/*.hpp)

# The conic solver is written in src/conic/; until its sources exist the pieces that call it
# (its Python binding, the SOCP demo) are left out instead of failing to link.
file(GLOB _conic_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/conic/*.cpp)
list(FILTER _conic_sources EXCLUDE REGEX "/cbf\\.cpp$")
if(_conic_sources)
    set(GLOBALOPT_HAVE_CONIC ON CACHE INTERNAL "src/conic has solver sources")
else()
    set(GLOBALOPT_HAVE_CONIC OFF CACHE INTERNAL "src/conic has solver sources")
    message(STATUS "globalopt: no conic solver sources yet; conic binding and demo skipped")
endif()

add_library(opencv_globalopt STATIC ${GLOBALOPT_SOURCES} ${GLOBALOPT_HEADERS})
set_target_properties(opencv_globalopt PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(opencv_globalopt
    PUBLIC  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(opencv_globalopt
    PUBLIC  ${OpenCV_LIBS} Eigen3::Eigen
    PRIVATE PkgConfig::IPOPT)
target_compile_options(opencv_globalopt PRIVATE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>
    # GCC 12 with AVX-512 (-march=native) warns falsely inside Eigen's kernels (reported at
    # avx512fintrin.h, so no per-file pragma placement is reliable): silenced once, here.
    $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
# The Ruiz sweeps' square roots (equilibration.cpp) vectorise only when std::sqrt need not set
# errno; their arguments are never negative, and the roots are the same correctly rounded ones.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/conic/equilibration.cpp PROPERTIES
    COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)
# The size-specialised cone kernels spell out the multiply-adds cones.cpp's loops fuse; the
# compiler must fuse no others (cone_kernels.cpp).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/conic/cone_kernels.cpp PROPERTIES
    COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)

# Tests, the binding and the samples reach the internal layers (conic, bnb, ...) through this.
add_library(opencv_globalopt_internal INTERFACE)
target_include_directories(opencv_globalopt_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(opencv_globalopt_internal INTERFACE opencv_globalopt PkgConfig::IPOPT)

if(GLOBALOPT_BUILD_TESTS)
    file(GLOB GLOBALOPT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*.cpp)
    if(GLOBALOPT_TEST_SOURCES)
        include(GoogleTest)
        add_executable(opencv_test_globalopt ${GLOBALOPT_TEST_SOURCES})
        target_include_directories(opencv_test_globalopt PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
        target_link_libraries(opencv_test_globalopt PRIVATE opencv_globalopt_internal GTest::gtest_main)
        # Tests that read files find them relative to the source tree.
        target_compile_definitions(opencv_test_globalopt PRIVATE
            GLOBALOPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
        gtest_discover_tests(opencv_test_globalopt DISCOVERY_TIMEOUT 60
                             PROPERTIES TIMEOUT 600)
    endif()
endif()

# C++ micro-benchmarks (perf/): built with the tests, run by hand (see perf/README.md).
if(GLOBALOPT_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/perf/perf_socp.cpp)
    add_executable(perf_socp ${CMAKE_CURRENT_SOURCE_DIR}/perf/perf_socp.cpp)
    target_link_libraries(perf_socp PRIVATE opencv_globalopt_internal)
endif()
