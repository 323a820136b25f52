# bpmcal-coordinator: store (SQLite, migrations), queue (leases), service (gRPC handlers).
set(MIGRATIONS_CC ${CMAKE_CURRENT_BINARY_DIR}/migrations_embedded.cc)
file(GLOB MIGRATION_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/migrations/*.sql)
add_custom_command(
  OUTPUT ${MIGRATIONS_CC}
  COMMAND ${CMAKE_COMMAND} -DMIGRATIONS_DIR=${CMAKE_SOURCE_DIR}/migrations
          -DOUTPUT=${MIGRATIONS_CC} -P ${CMAKE_CURRENT_SOURCE_DIR}/store/embed_migrations.cmake
  DEPENDS ${MIGRATION_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/store/embed_migrations.cmake
  COMMENT "embedding migrations/*.sql")

find_package(OpenSSL REQUIRED)  # SHA-256 of artifacts, constant-time token comparison

file(GLOB STORE_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/store/*.cc)
add_library(bpmcal_server_store STATIC ${STORE_SRCS} ${MIGRATIONS_CC})
target_include_directories(bpmcal_server_store PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_server_store PUBLIC bpmcal_grpc bpmcal_metrics SQLite::SQLite3 absl::status
                      absl::statusor absl::strings spdlog::spdlog Threads::Threads)

file(GLOB QUEUE_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/queue/*.cc)
add_library(bpmcal_server_queue STATIC ${QUEUE_SRCS})
target_link_libraries(bpmcal_server_queue PUBLIC bpmcal_server_store)

# Campaign engine: parameter space, objective, NLopt driver, optimizer threads.
find_package(NLopt REQUIRED)
file(GLOB CAMPAIGN_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/campaign/*.cc)
add_library(bpmcal_server_campaign STATIC ${CAMPAIGN_SRCS})
target_link_libraries(bpmcal_server_campaign PUBLIC bpmcal_server_queue bpmcal_formats NLopt::nlopt
                      OpenSSL::Crypto)

file(GLOB SERVICE_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/service/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/metrics/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/admin/*.cc)
add_library(bpmcal_server_service STATIC ${SERVICE_SRCS} ${CMAKE_CURRENT_SOURCE_DIR}/flags.cc)
target_link_libraries(bpmcal_server_service PUBLIC bpmcal_server_campaign bpmcal_formats bpmcal_net bpmcal_base
                      OpenSSL::Crypto PkgConfig::GRPCPP)
# Server reflection has no pkg-config file in Debian 12; the library sits beside grpc++.
find_library(GRPCPP_REFLECTION_LIB grpc++_reflection REQUIRED)
target_link_libraries(bpmcal_server_service PUBLIC ${GRPCPP_REFLECTION_LIB})

# The web dashboard (--http-listen): its own folder and library, linked only here.
add_subdirectory(http)

add_executable(bpmcal-coordinator ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
target_link_libraries(bpmcal-coordinator PRIVATE bpmcal_server_service bpmcal_server_http
                      absl::synchronization)
