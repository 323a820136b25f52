# bpmcal_formats: the spec-file formats (protobuf JSON), result-folder writers and THE spec
# validator (with the stability limit). Proto-only: it may include the header-only laws in
# solver/model/ but never links the solver, so the CLI and the coordinator stay solver-free.
file(GLOB BPMCAL_FORMATS_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER BPMCAL_FORMATS_SRCS EXCLUDE REGEX "_test\\.cc$")
find_package(OpenSSL REQUIRED)  # SHA-256 of bed files (sha256.h)
add_library(bpmcal_formats STATIC ${BPMCAL_FORMATS_SRCS})
target_include_directories(bpmcal_formats PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_formats PUBLIC bpmcal_model bpmcal_proto absl::status
                      absl::statusor absl::strings absl::str_format PRIVATE OpenSSL::Crypto)
