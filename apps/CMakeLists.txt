# SPDX-License-Identifier: MIT
# apps/common: the shared CLI helpers (static library hdr_cli). Every other folder under apps/
# is one tool, named after its folder, built from the .cpp files in it.
file(GLOB HDR_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp)
add_library(hdr_cli STATIC ${HDR_CLI_SOURCES})
target_include_directories(hdr_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdr_cli PUBLIC hdr CLI11::CLI11 PRIVATE hdr_warnings TBB::tbb)

file(GLOB HDR_APP_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${HDR_APP_DIRS})
  get_filename_component(tool ${dir} NAME)
  if(IS_DIRECTORY ${dir} AND NOT tool STREQUAL "common")
    file(GLOB tool_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(tool_sources)
      add_executable(${tool} ${tool_sources})
      target_link_libraries(${tool} PRIVATE hdr hdr_cli hdr_warnings)
      install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    endif()
  endif()
endforeach()
