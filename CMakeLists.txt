cmake_minimum_required(VERSION 3.24)
project(velogrow VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(VELOGROW_PYTHON "Build the pybind11 module velogrow._core" ON)
option(VELOGROW_TESTS "Build the GoogleTest suite" ON)
option(VELOGROW_BENCH "Build the benchmarks" ON)
option(VELOGROW_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

# -Wno-restrict, -Wno-maybe-uninitialized: GCC 12 false positives at -O3 (std::string
# operator+, GCC bug 105329; OpenMesh property vectors inlined from its headers).
set(VELOGROW_WARNINGS -Wall -Wextra -Wpedantic -Werror -Wno-missing-field-initializers -Wno-restrict
    -Wno-maybe-uninitialized)
if(VELOGROW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_path(GLM_INCLUDE_DIR glm/glm.hpp REQUIRED)
find_package(OpenMesh REQUIRED)

# --- core library: no Python, no Blender -----------------------------------
file(GLOB_RECURSE VELOGROW_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cpp/src/*.cpp)
add_library(velogrow_core STATIC ${VELOGROW_CORE_SOURCES})
target_include_directories(velogrow_core PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_include_directories(velogrow_core SYSTEM PUBLIC ${GLM_INCLUDE_DIR})
target_compile_options(velogrow_core PRIVATE ${VELOGROW_WARNINGS})
target_compile_definitions(velogrow_core PUBLIC GLM_FORCE_XYZW_ONLY _USE_MATH_DEFINES
                                                VELOGROW_VERSION="${PROJECT_VERSION}")
# OpenMesh is linked statically where Debian ships the archive, so the Python
# module carries no dependency on a system .so (it must load inside Blender).
find_library(OPENMESH_CORE_STATIC NAMES libOpenMeshCore.a)
if(OPENMESH_CORE_STATIC)
  target_link_libraries(velogrow_core PUBLIC ${OPENMESH_CORE_STATIC} Threads::Threads)
  target_include_directories(velogrow_core SYSTEM PUBLIC /usr/include)
else()
  target_link_libraries(velogrow_core PUBLIC OpenMeshCore Threads::Threads)
endif()
target_link_libraries(velogrow_core PUBLIC OpenMeshTools) # Decimater (bake/decimate.cpp)
if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  target_compile_options(velogrow_core PRIVATE -O3)
endif()

# --- Python module ------------------------------------------------------------
if(VELOGROW_PYTHON)
  find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB VELOGROW_BINDINGS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/bindings/*.cpp)
  pybind11_add_module(_core ${VELOGROW_BINDINGS})
  target_link_libraries(_core PRIVATE velogrow_core)
  target_compile_options(_core PRIVATE ${VELOGROW_WARNINGS})
  # $ORIGIN first: the Blender add-on zip ships the OpenMesh libraries next to
  # the module (the system's are found otherwise).
  set_target_properties(_core PROPERTIES BUILD_RPATH "$ORIGIN" INSTALL_RPATH "$ORIGIN")
  if(SKBUILD)
    install(TARGETS _core LIBRARY DESTINATION velogrow)
  else()
    # A plain CMake build drops the module next to the package sources.
    set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY
                                           ${PROJECT_SOURCE_DIR}/python/velogrow)
  endif()
endif()

# --- tests and benchmarks -------------------------------------------------------
if(VELOGROW_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  # CGAL is the independent self-intersection check of the bake tests.
  find_package(CGAL REQUIRED)
  file(GLOB VELOGROW_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/cpp/*.cpp)
  add_executable(velogrow_tests ${VELOGROW_TEST_SOURCES})
  target_link_libraries(velogrow_tests PRIVATE velogrow_core GTest::gtest GTest::gtest_main)
  target_compile_options(velogrow_tests PRIVATE ${VELOGROW_WARNINGS})
  target_compile_definitions(velogrow_tests PRIVATE VELOGROW_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
  if(CGAL_FOUND)
    target_link_libraries(velogrow_tests PRIVATE CGAL::CGAL)
    target_compile_definitions(velogrow_tests PRIVATE VELOGROW_HAVE_CGAL=1)
  endif()
  include(GoogleTest)
  gtest_discover_tests(velogrow_tests DISCOVERY_TIMEOUT 60)
endif()

if(VELOGROW_BENCH)
  file(GLOB VELOGROW_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.cpp)
  foreach(src ${VELOGROW_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE velogrow_core)
    target_compile_options(${name} PRIVATE ${VELOGROW_WARNINGS} -O3)
  endforeach()
endif()
