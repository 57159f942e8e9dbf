find_package(GTest REQUIRED)
include(GoogleTest)

# Any tests/<folder>/*.cpp is picked up: one test executable per folder, so adding a test is cheap.
set(PEBBLEDEM_CRUSH_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data/crush-tests" CACHE PATH
    "Real Zwick crush-test exports; tests that need them skip when the folder is absent")
file(GLOB PEBBLEDEM_TEST_FOLDERS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
# Each test executable is a unity build (PEBBLEDEM_UNITY; every test file keeps its helpers in a
# namespace of its own), with GoogleTest's header precompiled once for the folder executables
# (they share their flags) and once for each split-run one (PEBBLEDEM_PCH, ../CMakeLists.txt).
set(PEBBLEDEM_TEST_PCH <gtest/gtest.h> <fmt/format.h> <cmath> <filesystem> <fstream> <string> <vector>)
set(PEBBLEDEM_TEST_PCH_OWNER "")
function(pebbledem_test_build_speedups target)
  if(PEBBLEDEM_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON)
  endif()
  if(NOT PEBBLEDEM_PCH)
    return()
  endif()
  if(ARGN)
    target_precompile_headers(${target} REUSE_FROM ${ARGN})
  else()
    target_precompile_headers(${target} PRIVATE ${PEBBLEDEM_TEST_PCH})
  endif()
endfunction()
foreach(folder ${PEBBLEDEM_TEST_FOLDERS})
  # tests/mpi/ and tests/mpi_cli/ are built below: on thread ranks in every build, under mpirun
  # (their own main; mpirun started by the test) in an MPI build.
  if(IS_DIRECTORY ${folder} AND NOT folder MATCHES "/mpi(_cli)?$")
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
      pebbledem_test_build_speedups(test_${name} ${PEBBLEDEM_TEST_PCH_OWNER})
      if(NOT PEBBLEDEM_TEST_PCH_OWNER)
        set(PEBBLEDEM_TEST_PCH_OWNER test_${name})
      endif()
      gtest_discover_tests(test_${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60
                           PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
    endif()
  endif()
endforeach()

# MPI correctness tests (docs/validation.md): one executable with its own main (MPI_Init, output
# from rank 0, a failure on any rank fails all), run by CTest under `mpirun -np 2`. Each test is
# its own CTest entry "mpi.<Suite>.<Name>" through --gtest_filter.
# The same tests on thread ranks (parallel::run_as_thread_ranks): one process, any build, MPI or
# not; entries "ranks.<Suite>.<Name>", and the periodic split on 3 and 4 ranks.
file(GLOB split_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_*.cpp)
add_executable(test_thread_ranks ${split_test_sources} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/thread_ranks_main.cpp)
target_compile_options(test_thread_ranks PRIVATE ${PEBBLEDEM_WARNINGS})
target_link_libraries(test_thread_ranks PRIVATE pebbledem_lib GTest::gtest)
target_compile_definitions(test_thread_ranks PRIVATE PEBBLEDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
pebbledem_test_build_speedups(test_thread_ranks)
# "Suite.Name" of every TEST, TEST_F or RANKS_TEST line of `sources` (one CTest entry each).
function(pebbledem_test_names out)
  set(names)
  foreach(source ${ARGN})
    file(STRINGS ${source} lines REGEX "^(RANKS_)?TEST(_F)?\\(")
    foreach(line ${lines})
      string(REGEX REPLACE "^(RANKS_)?TEST(_F)?\\(([A-Za-z0-9_]+), *([A-Za-z0-9_]+)\\).*" "\\3.\\4" name "${line}")
      list(APPEND names ${name})
    endforeach()
  endforeach()
  set(${out} ${names} PARENT_SCOPE)
endfunction()
pebbledem_test_names(split_tests ${split_test_sources})
foreach(t ${split_tests})
  add_test(NAME ranks.${t} COMMAND test_thread_ranks --gtest_filter=${t})
  set_tests_properties(ranks.${t} PROPERTIES LABELS ranks PROCESSORS 2 ENVIRONMENT "OMP_NUM_THREADS=1;PEBBLEDEM_TEST_RANKS=2")
endforeach()
foreach(np 3 4)
  foreach(t DecomposedRun.SplittingThePeriodicAxisGivesTheSerialBits DecomposedRun.TimeBalanceGivesTheSlowerRankFewerPebbles)
    add_test(NAME ranks${np}.${t} COMMAND test_thread_ranks --gtest_filter=${t})
    set_tests_properties(ranks${np}.${t} PROPERTIES LABELS ranks PROCESSORS 2 ENVIRONMENT "OMP_NUM_THREADS=1;PEBBLEDEM_TEST_RANKS=${np}")
  endforeach()
endforeach()

if(PEBBLEDEM_MPI)
  file(GLOB mpi_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_*.cpp)
  list(APPEND mpi_sources ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_main.cpp)
  add_executable(test_mpi ${mpi_sources})
  pebbledem_test_build_speedups(test_mpi)
  target_compile_options(test_mpi PRIVATE ${PEBBLEDEM_WARNINGS})
  target_link_libraries(test_mpi PRIVATE pebbledem_lib GTest::gtest)
  target_compile_definitions(test_mpi PRIVATE
    PEBBLEDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    PEBBLEDEM_BINARY="$<TARGET_FILE:pebbledem>"
    PEBBLEDEM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_mpi pebbledem)
  # OpenMPI refuses root without --allow-run-as-root, and 2 ranks on fewer cores without
  # --oversubscribe; both are harmless otherwise.
  set(PEBBLEDEM_MPIEXEC_FLAGS ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe --allow-run-as-root ${MPIEXEC_PREFLAGS})
  pebbledem_test_names(mpi_tests ${mpi_sources})
  foreach(t ${mpi_tests})
    add_test(NAME mpi.${t} COMMAND ${MPIEXEC_EXECUTABLE} ${PEBBLEDEM_MPIEXEC_FLAGS} $<TARGET_FILE:test_mpi>
             ${MPIEXEC_POSTFLAGS} --gtest_filter=${t})
    set_tests_properties(mpi.${t} PROPERTIES LABELS mpi PROCESSORS 2
      ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive;OMPI_MCA_mpi_yield_when_idle=1")
  endforeach()
  # The periodic split on 3 ranks (1 x 3 x 1: each slab's two neighbours differ, one across the
  # wrap) and on a 2 x 2 grid (corners across the wrap), oversubscribed on 2 cores.
  foreach(np 3 4)
    add_test(NAME mpi${np}.DecomposedRun.SplittingThePeriodicAxisGivesTheSerialBits
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe --allow-run-as-root ${MPIEXEC_PREFLAGS}
                     $<TARGET_FILE:test_mpi> ${MPIEXEC_POSTFLAGS} --gtest_filter=DecomposedRun.SplittingThePeriodicAxisGivesTheSerialBits)
    set_tests_properties(mpi${np}.DecomposedRun.SplittingThePeriodicAxisGivesTheSerialBits PROPERTIES LABELS mpi PROCESSORS 2
      ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive;OMPI_MCA_mpi_yield_when_idle=1")
  endforeach()
endif()

# The command line split (tests/mpi_cli/): ordinary test executables that start
# `mpirun -np 2 pebbledem ...` (test_mpi_cli, MPI builds) or `pebbledem ... --ranks 2`
# (test_ranks_cli, every build) themselves.
file(GLOB mpi_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi_cli/*.cpp)
add_executable(test_ranks_cli ${mpi_cli_sources})
target_compile_options(test_ranks_cli PRIVATE ${PEBBLEDEM_WARNINGS})
target_link_libraries(test_ranks_cli PRIVATE GTest::gtest_main)
target_compile_definitions(test_ranks_cli PRIVATE
  PEBBLEDEM_SPLIT_BY_THREADS=1
  PEBBLEDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  PEBBLEDEM_BINARY="$<TARGET_FILE:pebbledem>")
add_dependencies(test_ranks_cli pebbledem)
pebbledem_test_build_speedups(test_ranks_cli)
gtest_discover_tests(test_ranks_cli TEST_PREFIX "ranks." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS ranks PROCESSORS 2 ENVIRONMENT "OMP_NUM_THREADS=1")
if(PEBBLEDEM_MPI)
  add_executable(test_mpi_cli ${mpi_cli_sources})
  target_compile_options(test_mpi_cli PRIVATE ${PEBBLEDEM_WARNINGS})
  target_link_libraries(test_mpi_cli PRIVATE GTest::gtest_main)
  target_compile_definitions(test_mpi_cli PRIVATE
    PEBBLEDEM_SPLIT_BY_THREADS=0
    PEBBLEDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    PEBBLEDEM_BINARY="$<TARGET_FILE:pebbledem>"
    PEBBLEDEM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_mpi_cli pebbledem)
  pebbledem_test_build_speedups(test_mpi_cli)
  gtest_discover_tests(test_mpi_cli TEST_PREFIX "mpi." DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS mpi PROCESSORS 2 ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
endif()
