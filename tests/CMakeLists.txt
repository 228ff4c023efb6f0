find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests: one binary, every tests/unit/*_test.cpp, each test registered with CTest.
# Tests find ../shared/data and generated data through these definitions.
file(GLOB STEPGUARD_UNIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
add_executable(stepguard_unit_tests ${STEPGUARD_UNIT_TEST_SOURCES})
target_link_libraries(stepguard_unit_tests PRIVATE stepguard_daemon stepguard_scenegen GTest::gtest_main)
target_compile_definitions(stepguard_unit_tests PRIVATE
  STEPGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STEPGUARD_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
gtest_discover_tests(stepguard_unit_tests DISCOVERY_TIMEOUT 60)
