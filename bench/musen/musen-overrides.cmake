# Injected into MUSEN's CMake run with -DCMAKE_PROJECT_INCLUDE (bench/musen/build-musen.sh), so
# that MUSEN's own sources and CMakeLists.txt stay untouched.
#
# Why: MUSEN 1.74.2's CMakeLists.txt SETs CMAKE_CUDA_ARCHITECTURES to 50..90 for any CUDA >= 11.8
# (a normal variable, so -DCMAKE_CUDA_ARCHITECTURES cannot win) and CMAKE_CUDA_STANDARD to 14.
# CUDA 13 has dropped every architecture below 75 (nvcc: "Unsupported gpu architecture") and its
# CCCL (thrust, cub) needs C++17. A deferred call runs after MUSEN's CMakeLists.txt has been read
# and sets the target properties that the generator actually uses.
#
# CUDA 13 also removed two cudaDeviceProp members that MUSEN reads (singleToDoublePrecisionPerfRatio,
# memoryClockRate); cuda13-compat.h (force-included) gives them back from the device attributes.
# And it moved thrust and cub under include/cccl, and their ABI namespace depends on a macro only
# nvcc defines (see below).
# One architecture only (the host compiler's __CUDA_ARCH_LIST__ below is built from it).
set(BPMCAL_MUSEN_CUDA_ARCH "90" CACHE STRING "The CUDA architecture to build MUSEN for")
if(NOT BPMCAL_MUSEN_CUDA_ARCH MATCHES "^[0-9]+$")
  message(FATAL_ERROR "BPMCAL_MUSEN_CUDA_ARCH must be one architecture, e.g. 90")
endif()
set(BPMCAL_MUSEN_COMPAT_H "${CMAKE_CURRENT_LIST_DIR}/cuda13-compat.h")
function(bpmcal_musen_override)
  foreach(t libmusen_static CMUSEN)
    if(TARGET ${t})
      set_property(TARGET ${t} PROPERTY CUDA_ARCHITECTURES ${BPMCAL_MUSEN_CUDA_ARCH})
      set_property(TARGET ${t} PROPERTY CUDA_STANDARD 17)
      # CUDA 13 moved thrust and cub to include/cccl, which nvcc searches but the host
      # compiler does not; MUSEN's .cpp files include thrust headers.
      target_include_directories(${t} PRIVATE "${CUDAToolkit_INCLUDE_DIRS}/cccl")
      # thrust and cub name their inline ABI namespace after __CUDA_ARCH_LIST__, which only nvcc
      # defines; MUSEN passes thrust vectors between .cpp and .cu files, so the host compiler
      # must see the same list (THRUST_300001_SM_900_NS, not ..._SM___CUDA_ARCH_LIST___NS).
      target_compile_definitions(${t} PRIVATE
        "$<$<COMPILE_LANGUAGE:CXX>:__CUDA_ARCH_LIST__=${BPMCAL_MUSEN_CUDA_ARCH}0>")
      target_compile_options(${t} PRIVATE
        "$<$<COMPILE_LANGUAGE:CXX>:SHELL:-include ${BPMCAL_MUSEN_COMPAT_H}>"
        "$<$<COMPILE_LANGUAGE:CUDA>:SHELL:--pre-include ${BPMCAL_MUSEN_COMPAT_H}>")
    endif()
  endforeach()
  message(STATUS "bpmcal: MUSEN CUDA architectures ${BPMCAL_MUSEN_CUDA_ARCH}, CUDA standard 17")
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL bpmcal_musen_override)
