# CUDA backend (built when nvcc is found). Compiles the model laws of solver/model/ unchanged.
# -fmad=false: no fused multiply-add contraction, like -ffp-contract=off on the host, so a law
# evaluated here gives the same bits as on the CPU (the agreement tests check it).
find_package(CUDAToolkit REQUIRED)
add_library(bpmcal_cuda STATIC law_kernels.cu batch_kernel.cu batch.cc cuda_backend.cc
            large_plan.cc)
target_include_directories(bpmcal_cuda PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_cuda PUBLIC bpmcal_model bpmcal_formats absl::status absl::statusor
                      absl::strings absl::str_format CUDA::cudart_static)
target_compile_options(bpmcal_cuda PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-fmad=false --expt-relaxed-constexpr -Xptxas=-v>)
set_target_properties(bpmcal_cuda PROPERTIES CUDA_ARCHITECTURES "90" CUDA_SEPARABLE_COMPILATION OFF)
