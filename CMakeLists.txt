cmake_minimum_required(VERSION 3.25)
project(stepguard VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(STEPGUARD_WERROR "Treat warnings as errors" ON)
option(STEPGUARD_BUILD_TESTS "Build the tests" ON)
# The scene generator and the kernels' benchmark: development tools the tests use and the
# package does not ship (off there, which also drops Google Benchmark from its build).
option(STEPGUARD_BUILD_TOOLS "Build the scene generator and the benchmarks" ON)
if(STEPGUARD_BUILD_TESTS AND NOT STEPGUARD_BUILD_TOOLS)
  message(FATAL_ERROR "STEPGUARD_BUILD_TESTS needs STEPGUARD_BUILD_TOOLS (the tests render scenes)")
endif()
# Kept outside the build tree, across clones and runs: the generated walks (tests/) and,
# through scripts/build, ccache's objects. scripts/cache-dir prints the same default.
if(DEFINED ENV{STEPGUARD_CACHE_DIR})
  set(cache_default "$ENV{STEPGUARD_CACHE_DIR}")
elseif(DEFINED ENV{XDG_CACHE_HOME})
  set(cache_default "$ENV{XDG_CACHE_HOME}/stepguard")
else()
  set(cache_default "$ENV{HOME}/.cache/stepguard")
endif()
set(STEPGUARD_CACHE_DIR "${cache_default}" CACHE PATH "Cache of generated walks, outside the build")
set(STEPGUARD_SANITIZE "" CACHE STRING "Sanitizers to build with: '', 'address,undefined' or 'thread'")
# The fuzz preset: clang, every object instrumented for libFuzzer, the fuzz programs only.
option(STEPGUARD_FUZZ "Build the libFuzzer programs of tests/fuzz (clang)" OFF)

# Warnings as errors on every target of the project (not on third-party headers,
# which come in as SYSTEM includes from Debian's packages).
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
                    -Wcast-align -Wunused -Woverloaded-virtual -Wconversion -Wsign-conversion
                    -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(STEPGUARD_WERROR)
  add_compile_options(-Werror)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # The fuzz preset's clang warns of every float widened to double, braced ones included,
  # which g++ (the project's compiler) takes as meant.
  add_compile_options(-Wno-double-promotion)
endif()
if(STEPGUARD_SANITIZE)
  add_compile_options(-fsanitize=${STEPGUARD_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${STEPGUARD_SANITIZE})
endif()
if(STEPGUARD_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# imgcodecs only for the scene generator and the tests: Debian's build links GDAL and a dozen
# more libraries, which the service does not load (drivers/image_files.h reads its images).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc calib3d imgcodecs)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET alsa)
pkg_check_modules(ESPEAK_NG REQUIRED IMPORTED_TARGET espeak-ng)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(LIBJPEG REQUIRED IMPORTED_TARGET libjpeg)
pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET libcamera)
pkg_check_modules(OPENNI2 IMPORTED_TARGET libopenni2)
find_path(READERWRITERQUEUE_INCLUDE_DIR readerwriterqueue/readerwriterqueue.h REQUIRED)

# Headers are included by their path from the repository root:
# #include "pipeline/hazards/dropoff_classifier.h".
include_directories(${PROJECT_SOURCE_DIR})
# One version for `stepguard --version`, the manual pages and the package
# (packaging/debian/changelog must name the same: the package build's smoke test checks
# it, and scripts/package does for the cross-built armhf binary under qemu-arm).
add_compile_definitions(STEPGUARD_VERSION="${PROJECT_VERSION}")

# Under ThreadSanitizer, OpenCV's (uninstrumented) TBB pool is switched off in every
# executable; see tests/support/serial_opencv.cpp.
if(STEPGUARD_SANITIZE STREQUAL "thread")
  add_library(stepguard_serial_opencv OBJECT tests/support/serial_opencv.cpp)
  target_include_directories(stepguard_serial_opencv SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  link_libraries(stepguard_serial_opencv)
endif()

add_subdirectory(pipeline)
add_subdirectory(drivers)
add_subdirectory(alerts)
add_subdirectory(config)
add_subdirectory(daemon)
if(STEPGUARD_BUILD_TOOLS)
  add_subdirectory(tools/scenegen)
  add_subdirectory(bench)
endif()

# What the package installs (packaging/debian: dh_auto_install runs this into
# debian/stepguard, the one binary package's tree).
include(GNUInstallDirs)
install(TARGETS stepguard RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES config/stepguard.yaml DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/stepguard)
install(FILES docs/stepguard.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES docs/stepguard.yaml.5 DESTINATION ${CMAKE_INSTALL_MANDIR}/man5)

if(STEPGUARD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STEPGUARD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
