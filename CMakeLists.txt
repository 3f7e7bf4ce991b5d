# globalopt: certified globally optimal multiview geometry (Kahl et al., IJCV 2008).
# One CMake project builds the C++ module (opencv_globalopt), its tests, the samples and the
# Python extension; `pip install .` drives the same project through scikit-build-core.
cmake_minimum_required(VERSION 3.18)
project(globalopt VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The solver's dense kernels (the shared block of arrow-structured KKT systems) gain from the
# build machine's vector units. On by default for source builds (tests, benchmarks, samples run
# where they are built); off for wheels (SKBUILD), which must run on any x86-64 machine.

# scikit-build-core sets SKBUILD: a wheel needs only the library and the extension.
if(SKBUILD)
    set(_globalopt_extras OFF)
else()
    set(_globalopt_extras ON)
endif()
option(GLOBALOPT_BUILD_TESTS "Build the GoogleTest suite" ${_globalopt_extras})
option(GLOBALOPT_BUILD_SAMPLES "Build samples/" ${_globalopt_extras})
option(GLOBALOPT_BUILD_PYTHON "Build the Python extension (pybind11)" ON)
option(GLOBALOPT_NATIVE "Compile for the build machine's CPU (-march=native, without AVX-512)"
       ${_globalopt_extras})
if(GLOBALOPT_NATIVE AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    add_compile_options(-march=native)
    # Without AVX-512 (AVX2 at most) where the CPU has it: Eigen uses 512-bit registers whenever
    # AVX-512 is on, and our solves — tens of microseconds each, between the caller's code (Python,
    # Ipopt, another solver) — ran markedly slower so. bench/socp.py (Python, the peers in between),
    # 5 interleaved runs: triangulation k = 10 at 0.155–0.185 ms with AVX-512, 0.145–0.167 ms
    # without; the first solve after three Clarabel solves 285–320 µs against 235 µs. (Consistent
    # with the known warm-up of 512-bit units on a core coming from other code; not measured
    # directly.)
    include(CheckCXXCompilerFlag)
    check_cxx_compiler_flag(-mno-avx512f GLOBALOPT_HAVE_NO_AVX512)
    if(GLOBALOPT_HAVE_NO_AVX512)
        add_compile_options(-mno-avx512f)
    endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GlobaloptDependencies)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(GLOBALOPT_BUILD_TESTS)
    enable_testing()  # here, at the top, so that `ctest` in the build directory sees the tests
endif()

add_subdirectory(modules/globalopt)
if(GLOBALOPT_BUILD_SAMPLES)
    add_subdirectory(samples)
endif()
if(GLOBALOPT_BUILD_PYTHON AND TARGET pybind11::module)
    add_subdirectory(python)
endif()
