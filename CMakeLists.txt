cmake_minimum_required(VERSION 3.25)
project(bpmcal VERSION 0.1.0 LANGUAGES C CXX)

# ---- options ---------------------------------------------------------------
option(BPMCAL_TESTS "Build the tests (ctest)" ON)
option(BPMCAL_BENCH "Build the benchmarks in bench/" ON)
option(BPMCAL_SERVICE "Build the coordinator, worker and CLI (needs gRPC, SQLite)" ON)
option(BPMCAL_FUZZ "Build the libFuzzer targets in fuzz/ (clang; ASan + UBSan everywhere)" OFF)
set(BPMCAL_CUDA "AUTO" CACHE STRING "Build the CUDA backend: ON, OFF or AUTO (when nvcc is found)")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Determinism: no fused multiply-add contraction or fast-math, so the same source gives
# the same bits whatever the optimiser decides (x86-64 baseline has no FMA anyway).
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>
                    $<$<COMPILE_LANGUAGE:CXX>:-Wall> $<$<COMPILE_LANGUAGE:CXX>:-Wextra>)

# ---- CUDA (optional) -------------------------------------------------------
set(BPMCAL_HAVE_CUDA OFF)
if(NOT BPMCAL_CUDA STREQUAL "OFF")
  include(CheckLanguage)
  if(NOT CMAKE_CUDA_COMPILER AND EXISTS /usr/local/cuda/bin/nvcc)
    set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc)
  endif()
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    enable_language(CUDA)
    set(CMAKE_CUDA_STANDARD 17)  # CMake 3.25 knows no CUDA20 dialect; the laws need only C++17
    set(CMAKE_CUDA_ARCHITECTURES 90)
    set(BPMCAL_HAVE_CUDA ON)
  elseif(BPMCAL_CUDA STREQUAL "ON")
    message(FATAL_ERROR "BPMCAL_CUDA=ON but no CUDA compiler was found")
  endif()
endif()
message(STATUS "bpmcal: CUDA backend ${BPMCAL_HAVE_CUDA}")

# ---- dependencies (Debian 12 packages; scripts/install-deps.sh) -------------
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(absl REQUIRED)
find_package(Protobuf REQUIRED)
if(BPMCAL_SERVICE)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(GRPCPP REQUIRED IMPORTED_TARGET grpc++)
  find_package(SQLite3 REQUIRED)
  find_package(spdlog REQUIRED)
  find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
endif()
if(BPMCAL_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

# Code version baked into run facts: stamped at every build (cmake/version_stamp.cmake), so an
# incremental build names the commit it was built from.
set(BPMCAL_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/bpmcal_version_stamp.h)
add_custom_target(bpmcal_version_stamp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${BPMCAL_VERSION_HEADER}
          -DPROJECT_VERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/version_stamp.cmake
  BYPRODUCTS ${BPMCAL_VERSION_HEADER}
  COMMENT "Stamping the code version"
  VERBATIM)

if(BPMCAL_FUZZ)
  # Every target of a fuzz build is instrumented: coverage guides libFuzzer through our code
  # and the generated protobuf code, ASan/UBSan turn a bad access or UB into a crash.
  add_compile_options(-fsanitize=address,undefined -fsanitize=fuzzer-no-link
                      -fno-sanitize-recover=all -g)
  add_link_options(-fsanitize=address,undefined)
endif()
add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(solver)
if(BPMCAL_FUZZ)
  add_subdirectory(fuzz)
endif()
if(BPMCAL_SERVICE)
  foreach(dir server worker client)
    if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
endif()
if(BPMCAL_TESTS AND EXISTS ${CMAKE_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()
if(BPMCAL_BENCH AND EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
# install() rules for binaries, systemd units, docs and deploy files (cmake --install).
add_subdirectory(deploy)
