cmake_minimum_required(VERSION 3.18)
project(oad2d VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OAD2D_BUILD_TESTS "Build the GoogleTest suites" ON)
option(OAD2D_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(OAD2D_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(OAD2D_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer harnesses of the parsers (tests/fuzz, scripts/fuzz.sh): a build folder of its own,
# compiled by Debian's clang with every library instrumented.
option(OAD2D_FUZZ "Build the libFuzzer harnesses (clang only; scripts/fuzz.sh)" OFF)
if(OAD2D_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "OAD2D_FUZZ needs clang (CXX=clang++): libFuzzer is part of clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(cmake/Oad2dModules.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
# Networks (LibTorch, CPU) and video (OpenCV + contrib for TV-L1 flow). Torch headers stay
# inside the .cpp files of the modules that run networks (nn, vision, ...).
find_package(Torch REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio video optflow)
# cpp-httplib (Debian's libcpp-httplib-dev, compiled with OpenSSL): the LLM client in detect/.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# OpenSSL's SHA-256 (libssl-dev, there for cpp-httplib anyway): eval-videos' clip and model checksums.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# libmosquitto (Debian's libmosquitto-dev): the MQTT alert sink of `oad2d watch`.
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
# yaml-cpp (Debian's libyaml-cpp-dev): `oad2d watch --config cameras.yaml`.
find_package(yaml-cpp REQUIRED)

# Public headers are included as <oad2d/module/header.hpp> both in the source tree and once
# installed. The sources live in src/<module>/ (DESIGN.md §2); the committed link
# include/oad2d → ../src gives them that prefix without moving them. The include path is the
# same for every build folder, so ccache shares objects between build/, build-asan/, ...
set(OAD2D_BUILD_INCLUDE_DIR "${CMAKE_SOURCE_DIR}/include")
file(STRINGS src/core/version.hpp _version_line REGEX "define OAD2D_VERSION \"")
if(NOT _version_line MATCHES "\"${PROJECT_VERSION}\"")
  message(FATAL_ERROR "src/core/version.hpp (${_version_line}) != project version ${PROJECT_VERSION}")
endif()

# One static library per module so that a test binary links only what it tests; oad2d::oad2d
# bundles them for consumers.
oad2d_module(core
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json spdlog::spdlog ZLIB::ZLIB)
oad2d_module(skeleton DEPS oad2d_core)
oad2d_module(eval DEPS oad2d_core OpenSSL::Crypto)
oad2d_module(motion DEPS oad2d_core oad2d_skeleton)
oad2d_module(datasets DEPS oad2d_core oad2d_skeleton oad2d_motion)
oad2d_module(synth DEPS oad2d_core oad2d_skeleton oad2d_motion oad2d_datasets)
oad2d_module(nn DEPS oad2d_core torch)
oad2d_module(tokens DEPS oad2d_core oad2d_motion oad2d_nn)
oad2d_module(language DEPS oad2d_core oad2d_motion oad2d_nn oad2d_tokens)
oad2d_module(vision DEPS oad2d_core oad2d_skeleton oad2d_nn ${OpenCV_LIBS})
oad2d_module(trajectory DEPS oad2d_core oad2d_skeleton oad2d_motion oad2d_nn)
oad2d_module(detect DEPS oad2d_core oad2d_skeleton oad2d_motion oad2d_nn oad2d_language PkgConfig::HTTPLIB)
# Alert sinks and operations endpoints of `oad2d watch`: torch-free, OpenCV-free.
oad2d_module(alerts DEPS oad2d_core PkgConfig::HTTPLIB PkgConfig::MOSQUITTO)
oad2d_module(lift DEPS oad2d_core oad2d_skeleton oad2d_motion oad2d_trajectory oad2d_vision)
oad2d_module(pipeline DEPS oad2d_core oad2d_skeleton oad2d_motion oad2d_vision oad2d_lift oad2d_trajectory
  oad2d_detect oad2d_alerts yaml-cpp)
# Offline layer: trainers, evaluations on datasets and the CLI's jobs on motion files. The
# runtime modules above never link it (nor datasets/synth): scripts/check_deps.py.
oad2d_module(train DEPS oad2d_core oad2d_skeleton oad2d_motion oad2d_datasets oad2d_eval
  oad2d_nn oad2d_tokens oad2d_language oad2d_trajectory oad2d_detect)
# c10d's Gloo process group (nn/distributed.cpp): Debian's libtorch is built with it (its
# CMake target defines USE_C10D_GLOO); the headers include Gloo's own (libgloo-dev).
find_path(GLOO_INCLUDE_DIR gloo/algorithm.h REQUIRED)
# Where core/model_dir.cpp looks for the models folders after $OAD2D_MODEL_DIR and ./models.
set_property(SOURCE src/core/model_dir.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  OAD2D_SOURCE_DIR="${CMAKE_SOURCE_DIR}" OAD2D_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}")

add_library(oad2d INTERFACE)
target_link_libraries(oad2d INTERFACE ${OAD2D_MODULES})
add_library(oad2d::oad2d ALIAS oad2d)

add_subdirectory(apps/oad2d)

if(OAD2D_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OAD2D_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(OAD2D_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# ---- install + package config -------------------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS ${OAD2D_MODULES} oad2d EXPORT oad2dTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Public headers only: the private *_torch.hpp ones (LibTorch modules shared by a stage's .cpp
# files, its trainer and tests) stay in the source tree; scripts/check_deps.py checks that no
# public header includes one.
install(DIRECTORY src/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/oad2d
  FILES_MATCHING PATTERN "*.hpp" PATTERN "*_torch.hpp" EXCLUDE)
install(EXPORT oad2dTargets NAMESPACE oad2d:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/oad2d)
configure_package_config_file(cmake/oad2dConfig.cmake.in
  "${CMAKE_BINARY_DIR}/oad2dConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/oad2d)
write_basic_package_version_file("${CMAKE_BINARY_DIR}/oad2dConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_BINARY_DIR}/oad2dConfig.cmake" "${CMAKE_BINARY_DIR}/oad2dConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/oad2d)
