# libFuzzer targets for every parser a user can feed llctrack. Configure with
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DLLCTRACK_FUZZ=ON -DLLCTRACK_BUILD_TESTS=OFF
# (scripts/run_fuzzers.sh does this). Each tests/fuzz/<name>_fuzz.cc becomes
# the executable <name>_fuzz; its seed corpus is tests/fuzz/corpus/<name>/.
file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
foreach(src ${fuzz_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # Parsers only; the motion priors' reader lives with the trackers, whose
  # module brings the renderer along.
  target_link_libraries(${name} PRIVATE llctrack_util llctrack_eval llctrack_mocap llctrack_camera llctrack_body
                        llctrack_learn)
  if(name STREQUAL "priors_fuzz")
    target_link_libraries(${name} PRIVATE llctrack_track)
  endif()
  target_compile_definitions(${name} PRIVATE LLCTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
