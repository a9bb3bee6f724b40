# SPDX-License-Identifier: MIT
# One library, one folder per concern. Sources are globbed per module so that adding a file to
# a module needs no edit here (CONFIGURE_DEPENDS re-globs on build).
file(GLOB_RECURSE HDR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
file(GLOB_RECURSE HDR_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/hdr/*.h)

add_library(hdr ${HDR_SOURCES})
add_library(hdr::hdr ALIAS hdr)
set_target_properties(hdr PROPERTIES EXPORT_NAME hdr POSITION_INDEPENDENT_CODE ON)
target_sources(hdr PUBLIC FILE_SET HEADERS BASE_DIRS include FILES ${HDR_HEADERS})
target_include_directories(hdr PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(hdr PUBLIC cxx_std_20)
target_compile_definitions(hdr PRIVATE HDR_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(hdr
  PUBLIC Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:hdr_warnings> Threads::Threads ${OpenCV_LIBS} OpenEXR::OpenEXR Ceres::ceres TBB::tbb
          ZLIB::ZLIB JPEG::JPEG TIFF::TIFF
          PkgConfig::EXIV2 PkgConfig::LIBRAW)
