# server/http: the coordinator's web dashboard (docs/dashboard.md). cpp-httplib from Debian
# (libcpp-httplib-dev; a compiled library, so its pkg-config flags must match: OpenSSL, zlib,
# brotli support are part of its ABI). Assets are embedded at build time.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

set(ASSETS_CC ${CMAKE_CURRENT_BINARY_DIR}/assets_embedded.cc)
file(GLOB ASSET_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/assets/*)
add_custom_command(
  OUTPUT ${ASSETS_CC}
  COMMAND ${CMAKE_COMMAND} -DASSETS_DIR=${CMAKE_CURRENT_SOURCE_DIR}/assets -DOUTPUT=${ASSETS_CC}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${ASSET_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "embedding server/http/assets")

file(GLOB HTTP_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(bpmcal_server_http STATIC ${HTTP_SRCS} ${ASSETS_CC})
target_include_directories(bpmcal_server_http PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_server_http PUBLIC bpmcal_server_service PkgConfig::HTTPLIB)
