find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests: one binary, every tests/unit/*_test.cpp, each test registered with CTest.
# Tests find ../shared/data and generated data through these definitions.
file(GLOB STEPGUARD_UNIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
# ThreadSanitizer looks for races, so its build has only the unit tests of code with
# threads of its own (the players, the queues, the capture and IMU streams); the pure
# algorithms' tests run in the release and ASan builds, and the integration tests below
# run the threaded runtime under TSan too. A name here that no longer exists fails.
if(STEPGUARD_SANITIZE STREQUAL "thread")
  set(threaded frame_queue haptics audio audio_obstacle iio_imu gpio_chip alsa_loopback
               replay_source v4l2_capture libcamera_capture openni2_capture)
  set(STEPGUARD_UNIT_TEST_SOURCES "")
  foreach(name IN LISTS threaded)
    set(source ${CMAKE_CURRENT_SOURCE_DIR}/unit/${name}_test.cpp)
    if(NOT EXISTS ${source})
      message(FATAL_ERROR "tests/CMakeLists.txt: no ${source} for the TSan build")
    endif()
    list(APPEND STEPGUARD_UNIT_TEST_SOURCES ${source})
  endforeach()
endif()
# The board's cross build tests the code that runs on the board and is not bound to a
# device the emulator lacks: the algorithms (the NEON kernels above all), the alert logic,
# the decoders and parsers. The offline tools (evaluation, training, calibration, the scene
# generator) and the real-time players (audio, motors) are tested on the host.
if(CMAKE_CROSSCOMPILING)
  set(board accessible_section alert_stage area_reducer arbiter arbiter_obstacle block_matcher
            calibration camera_health config depth_camera device_notices dropoff_classifier
            euroc_imu frame_queue gait_model gait_walking_imu ground_geometry
            ground_plane_fitter ground_tracker ground_tracker_gyro gyro hazard_report
            height_tally iio_imu image_files low_light obstacle_detector plane_normal
            recorded_gyro replay_source search_bands staircase_scene stereo_pairing)
  set(STEPGUARD_UNIT_TEST_SOURCES "")
  foreach(name IN LISTS board)
    set(source ${CMAKE_CURRENT_SOURCE_DIR}/unit/${name}_test.cpp)
    if(NOT EXISTS ${source})
      message(FATAL_ERROR "tests/CMakeLists.txt: no ${source} for the board's build")
    endif()
    list(APPEND STEPGUARD_UNIT_TEST_SOURCES ${source})
  endforeach()
endif()
add_executable(stepguard_unit_tests ${STEPGUARD_UNIT_TEST_SOURCES} support/mount_truth.cpp)
target_link_libraries(stepguard_unit_tests PRIVATE stepguard_daemon stepguard_scenegen GTest::gtest_main)
target_compile_definitions(stepguard_unit_tests PRIVATE
  STEPGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STEPGUARD_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
gtest_discover_tests(stepguard_unit_tests DISCOVERY_TIMEOUT 60)

# A cross build (scripts/test armhf) runs the unit tests on the emulated board; the walks,
# the CLI, the report and the VM tests run on the host's build.
if(CMAKE_CROSSCOMPILING)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
    add_test(NAME ArmBaselineHasNoNeon
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/armhf/baseline_has_no_neon.sh
                     ${CMAKE_OBJDUMP} $<TARGET_FILE:stepguard_pipeline>)
  endif()
  return()
endif()

# Integration tests: generated walks replayed through the whole pipeline. The walks are
# rendered once per version of the scene generator (a hash of its sources and of the walk
# fixture, which sets their layout) into a cache outside the build tree, shared by every
# preset, every clone and CI's next run: STEPGUARD_CACHE_DIR/generated/HASH, the cache
# being ~/.cache/stepguard unless the environment names another at configure time.
set(walk_inputs ${PROJECT_SOURCE_DIR}/tests/integration/walk_fixture.cpp
                ${PROJECT_SOURCE_DIR}/tests/integration/walk_fixture.h)
file(GLOB scenegen_sources ${PROJECT_SOURCE_DIR}/tools/scenegen/*.cpp
                           ${PROJECT_SOURCE_DIR}/tools/scenegen/*.h)
list(APPEND walk_inputs ${scenegen_sources})
list(SORT walk_inputs)
set(walk_hashes "")
foreach(file IN LISTS walk_inputs)
  file(SHA256 ${file} file_hash)
  string(APPEND walk_hashes "${file_hash}\n")
endforeach()
string(SHA256 walks_version "${walk_hashes}")
string(SUBSTRING ${walks_version} 0 16 walks_version)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${walk_inputs})
set(STEPGUARD_GENERATED_DIR ${STEPGUARD_CACHE_DIR}/generated/${walks_version})
message(STATUS "Generated walks: ${STEPGUARD_GENERATED_DIR}")
# build/generated links to them (the docs' and scripts' commands name walks there); a real
# folder of that name, an older tree's, is left alone.
set(generated_link ${PROJECT_SOURCE_DIR}/build/generated)
if(IS_SYMLINK ${generated_link} OR NOT EXISTS ${generated_link})
  file(MAKE_DIRECTORY ${STEPGUARD_GENERATED_DIR} ${PROJECT_SOURCE_DIR}/build)
  file(REMOVE ${generated_link})
  file(CREATE_LINK ${STEPGUARD_GENERATED_DIR} ${generated_link} RESULT link_result SYMBOLIC)
  if(NOT link_result EQUAL 0)
    message(WARNING "build/generated: ${link_result}")
  endif()
endif()

# The walk fixture, compiled once for the three programs that render or replay walks.
add_library(stepguard_walk_fixture OBJECT integration/walk_fixture.cpp)
target_link_libraries(stepguard_walk_fixture PUBLIC stepguard_daemon stepguard_scenegen GTest::gtest)
target_compile_definitions(stepguard_walk_fixture PRIVATE
  STEPGUARD_GENERATED_DIR="${STEPGUARD_GENERATED_DIR}")

add_executable(stepguard_integration_tests
  integration/audio_walk_test.cpp
  integration/ground_walk_test.cpp
  integration/matcher_agreement_test.cpp
  integration/haptic_walk_test.cpp
  integration/obstacle_walk_test.cpp
  integration/service_notify_test.cpp
  integration/walk_test.cpp
  support/mount_truth.cpp
)
target_link_libraries(stepguard_integration_tests PRIVATE stepguard_walk_fixture stepguard_daemon
                                                          stepguard_scenegen GTest::gtest_main)
target_compile_definitions(stepguard_integration_tests PRIVATE
  STEPGUARD_BINARY="$<TARGET_FILE:stepguard>")
add_dependencies(stepguard_integration_tests stepguard)
gtest_discover_tests(stepguard_integration_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 900 LABELS integration
                                FIXTURES_REQUIRED generated_walks)

# The walks the integration tests share, rendered once before any of them starts
# (integration/render_walks.cpp): two tests starting on the same list under ctest -j would
# each render it.
add_executable(stepguard_render_walks integration/render_walks.cpp)
target_link_libraries(stepguard_render_walks PRIVATE stepguard_walk_fixture stepguard_daemon
                                                     stepguard_scenegen GTest::gtest)
add_test(NAME render_walks COMMAND stepguard_render_walks)
set_tests_properties(render_walks PROPERTIES TIMEOUT 1800 LABELS integration
                                             FIXTURES_SETUP generated_walks)

# Steady-state allocation counting replaces the allocator's entry points, which the
# sanitizers' own allocators also do: release builds only.
if(NOT STEPGUARD_SANITIZE)
  add_executable(stepguard_alloc_tests
    alloc/allocation_counter.cpp
    alloc/steady_state_test.cpp
  )
  target_include_directories(stepguard_alloc_tests PRIVATE integration)
  target_link_libraries(stepguard_alloc_tests PRIVATE stepguard_walk_fixture stepguard_daemon
                                                      stepguard_scenegen GTest::gtest_main)
  gtest_discover_tests(stepguard_alloc_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 900 LABELS integration
                                  FIXTURES_REQUIRED generated_walks)
endif()

# The binary as a user runs it.
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:stepguard>
                          $<TARGET_FILE:stepguard-scenegen> ${PROJECT_SOURCE_DIR}
                          ${CMAKE_CURRENT_BINARY_DIR}/cli ${STEPGUARD_GENERATED_DIR}/cli)
set_tests_properties(cli PROPERTIES TIMEOUT 1800 LABELS integration)

# SIGTERM, SIGINT and SIGHUP at several moments of a slow start: a clean stop, or a reload.
add_test(NAME startup_signals
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/startup_signals_test.sh
                 $<TARGET_FILE:stepguard> $<TARGET_FILE:stepguard-scenegen>
                 ${CMAKE_CURRENT_BINARY_DIR}/startup_signals)
set_tests_properties(startup_signals PROPERTIES TIMEOUT 1800 LABELS integration)

# The evaluation report, opened in headless Chromium (single-threaded: not under TSan).
if(NOT STEPGUARD_SANITIZE STREQUAL "thread")
  add_test(NAME report COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report/report_test.sh
                               $<TARGET_FILE:stepguard> $<TARGET_FILE:stepguard-scenegen>
                               ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/report
                               ${STEPGUARD_GENERATED_DIR}/report)
  set_tests_properties(report PROPERTIES TIMEOUT 600 LABELS integration)
endif()

# The motors on a real GPIO chip, the sounds on a loopback card and two vivid cameras in a
# qemu VM (tests/vm/run_device_vm.sh): the release build's binaries, run in the guest on
# the host's tree.
if(NOT STEPGUARD_SANITIZE)
  add_test(NAME device_vm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vm/run_device_vm.sh
                                  ${PROJECT_SOURCE_DIR} $<TARGET_FILE:stepguard_unit_tests>
                                  $<TARGET_FILE:stepguard_integration_tests>
                                  $<TARGET_FILE:stepguard> ${CMAKE_CURRENT_BINARY_DIR}/vm)
  # The guest sees the host's tree read-only: the walk it replays (the curb walk, in
  # HapticWalk) must be rendered first (the fixture). The longest test, it starts first
  # (COST), and the other suites share the second core meanwhile.
  set_tests_properties(device_vm PROPERTIES TIMEOUT 3000 LABELS "integration;vm" COST 10000
                                          FIXTURES_REQUIRED generated_walks)
endif()
