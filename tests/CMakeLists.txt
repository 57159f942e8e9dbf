find_package(GTest REQUIRED)
include(GoogleTest)

# Any tests/<folder>/*.cpp is picked up: one test executable per folder, so adding a test is cheap.
set(PEBBLEDEM_CRUSH_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data/crush-tests" CACHE PATH
    "Real Zwick crush-test exports; tests that need them skip when the folder is absent")
file(GLOB PEBBLEDEM_TEST_FOLDERS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(folder ${PEBBLEDEM_TEST_FOLDERS})
  if(IS_DIRECTORY ${folder})
    get_filename_component(name ${folder} NAME)
    file(GLOB sources CONFIGURE_DEPENDS ${folder}/*.cpp)
    if(sources)
      add_executable(test_${name} ${sources})
      target_compile_options(test_${name} PRIVATE ${PEBBLEDEM_WARNINGS})
      target_link_libraries(test_${name} PRIVATE pebbledem_lib GTest::gtest_main)
      target_compile_definitions(test_${name} PRIVATE
        PEBBLEDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
        PEBBLEDEM_BINARY="$<TARGET_FILE:pebbledem>"
        PEBBLEDEM_CRUSH_DATA_DIR="${PEBBLEDEM_CRUSH_DATA_DIR}")
      add_dependencies(test_${name} pebbledem)
      gtest_discover_tests(test_${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60
                           PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
    endif()
  endif()
endforeach()
