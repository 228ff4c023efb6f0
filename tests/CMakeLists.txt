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
# rendered once into build/generated and kept, shared by the release and sanitizer builds.
add_executable(stepguard_integration_tests
  integration/audio_walk_test.cpp
  integration/ground_walk_test.cpp
  integration/matcher_agreement_test.cpp
  integration/haptic_walk_test.cpp
  integration/obstacle_walk_test.cpp
  integration/walk_fixture.cpp
  integration/service_notify_test.cpp
  integration/walk_test.cpp
  support/mount_truth.cpp
)
target_link_libraries(stepguard_integration_tests PRIVATE stepguard_daemon stepguard_scenegen
                                                          GTest::gtest_main)
target_compile_definitions(stepguard_integration_tests PRIVATE
  STEPGUARD_GENERATED_DIR="${PROJECT_SOURCE_DIR}/build/generated"
  STEPGUARD_BINARY="$<TARGET_FILE:stepguard>")
add_dependencies(stepguard_integration_tests stepguard)
gtest_discover_tests(stepguard_integration_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 900 LABELS integration
                                FIXTURES_REQUIRED generated_walks)

# The walks the integration tests share, rendered once before any of them starts
# (integration/render_walks.cpp): two tests starting on the same list under ctest -j would
# each render it.
add_executable(stepguard_render_walks integration/render_walks.cpp integration/walk_fixture.cpp)
target_link_libraries(stepguard_render_walks PRIVATE stepguard_daemon stepguard_scenegen GTest::gtest)
target_compile_definitions(stepguard_render_walks PRIVATE
  STEPGUARD_GENERATED_DIR="${PROJECT_SOURCE_DIR}/build/generated")
add_test(NAME render_walks COMMAND stepguard_render_walks)
set_tests_properties(render_walks PROPERTIES TIMEOUT 1800 LABELS integration
                                             FIXTURES_SETUP generated_walks)

# Steady-state allocation counting replaces the allocator's entry points, which the
# sanitizers' own allocators also do: release builds only.
if(NOT STEPGUARD_SANITIZE)
  add_executable(stepguard_alloc_tests
    alloc/allocation_counter.cpp
    alloc/steady_state_test.cpp
    integration/walk_fixture.cpp
  )
  target_include_directories(stepguard_alloc_tests PRIVATE integration)
  target_link_libraries(stepguard_alloc_tests PRIVATE stepguard_daemon stepguard_scenegen
                                                      GTest::gtest_main)
  target_compile_definitions(stepguard_alloc_tests PRIVATE
    STEPGUARD_GENERATED_DIR="${PROJECT_SOURCE_DIR}/build/generated")
  gtest_discover_tests(stepguard_alloc_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 900 LABELS integration
                                  FIXTURES_REQUIRED generated_walks)
endif()

# The binary as a user runs it.
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:stepguard>
                          $<TARGET_FILE:stepguard-scenegen> ${PROJECT_SOURCE_DIR}
                          ${CMAKE_CURRENT_BINARY_DIR}/cli)
set_tests_properties(cli PROPERTIES TIMEOUT 300 LABELS integration)

# The evaluation report, opened in headless Chromium (single-threaded: not under TSan).
if(NOT STEPGUARD_SANITIZE STREQUAL "thread")
  add_test(NAME report COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report/report_test.sh
                               $<TARGET_FILE:stepguard> $<TARGET_FILE:stepguard-scenegen>
                               ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/report)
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
  # HapticWalk) must be rendered first. It runs after the audio walk, which replays the
  # same walk, as before the fixture.
  set_tests_properties(device_vm PROPERTIES TIMEOUT 1200 LABELS "integration;vm"
                                          FIXTURES_REQUIRED generated_walks
                                          DEPENDS AudioWalk.SoundsFollowTheLabelsOfACurbWalk)
endif()
