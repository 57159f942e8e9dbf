# libFuzzer targets, one per reader (scripts/fuzz.sh builds them with clang into build-fuzz/ and
# runs each for a bounded time on its seed corpus in fuzz/corpus/<target>/). The library itself is
# built with -fsanitize=fuzzer-no-link,address,undefined by the top-level PEBBLEDEM_FUZZ option.
file(GLOB PEBBLEDEM_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${PEBBLEDEM_FUZZ_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE ${PEBBLEDEM_WARNINGS} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE pebbledem_lib)
endforeach()
