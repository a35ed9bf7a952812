cmake_minimum_required(VERSION 3.20)
project(llctrack VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the trackers and the learning are numerically heavy.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LLCTRACK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LLCTRACK_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(LLCTRACK_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LLCTRACK_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d video)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(nanoflann REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(EXPAT REQUIRED)

add_compile_definitions(LLCTRACK_VERSION="${PROJECT_VERSION}")
set(LLCTRACK_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)
if(LLCTRACK_FUZZ)
  # Instrument the library for coverage; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(LLCTRACK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Shaders are embedded at build time (so the binary is relocatable) and also
# looked up next to the binary at run time, which lets a developer edit them
# without rebuilding; see src/render/shader_source.cc.
file(GLOB LLCTRACK_SHADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl)
set(LLCTRACK_EMBEDDED_SHADERS ${PROJECT_BINARY_DIR}/generated/embedded_shaders.cc)
add_custom_command(
  OUTPUT ${LLCTRACK_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} -DOUT=${LLCTRACK_EMBEDDED_SHADERS}
          -DSHADER_DIR=${PROJECT_SOURCE_DIR}/shaders
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${LLCTRACK_SHADERS} ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding GLSL shaders")

# The commit the binaries are built from (util/build_info.h), looked up at
# every build; LLCTRACK_COMMIT names it for a source tree without git.
set(LLCTRACK_COMMIT "" CACHE STRING "the source's commit where it is not a git work tree")
set(LLCTRACK_BUILD_INFO ${PROJECT_BINARY_DIR}/generated/build_info.cc)
add_custom_target(llctrack_build_info
  COMMAND ${CMAKE_COMMAND} -DOUT=${LLCTRACK_BUILD_INFO} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DVERSION=${PROJECT_VERSION} -DCOMMIT=${LLCTRACK_COMMIT}
          -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${LLCTRACK_BUILD_INFO}
  COMMENT "Recording the source commit")

# One static library per architectural module (src/<module>/*.cc). Modules
# list their dependencies so a test binary only needs the modules it tests.
function(llctrack_module name)
  cmake_parse_arguments(ARG "" "" "DEPS;EXTRA_SOURCES" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cc)
  if(NOT srcs)
    # A module not written yet: an interface target keeps the graph whole.
    add_library(llctrack_${name} INTERFACE)
    target_include_directories(llctrack_${name} INTERFACE ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(llctrack_${name} INTERFACE ${ARG_DEPS})
    return()
  endif()
  add_library(llctrack_${name} STATIC ${srcs} ${ARG_EXTRA_SOURCES})
  target_include_directories(llctrack_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include
                                             PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(llctrack_${name} PRIVATE ${LLCTRACK_WARNINGS})
  target_link_libraries(llctrack_${name} PUBLIC ${ARG_DEPS})
endfunction()

llctrack_module(util DEPS Eigen3::Eigen nlohmann_json::nlohmann_json ${OpenCV_LIBS} TBB::tbb Threads::Threads
                EXPAT::EXPAT EXTRA_SOURCES ${LLCTRACK_BUILD_INFO})
add_dependencies(llctrack_util llctrack_build_info)
llctrack_module(mocap DEPS llctrack_util)
llctrack_module(camera DEPS llctrack_util yaml-cpp)
llctrack_module(body DEPS llctrack_mocap)
llctrack_module(render DEPS llctrack_body llctrack_camera PkgConfig::OSMESA glm::glm
                EXTRA_SOURCES ${LLCTRACK_EMBEDDED_SHADERS})
llctrack_module(learn DEPS llctrack_body nanoflann::nanoflann)
llctrack_module(likelihood DEPS llctrack_render)
# Lets the fast analytic model's clamps and minima vectorise (select on
# compares); no result depends on floating-point traps.
set_source_files_properties(src/likelihood/analytic_fast.cc PROPERTIES COMPILE_OPTIONS
                            -fno-trapping-math)
llctrack_module(synth DEPS llctrack_render llctrack_eval)
llctrack_module(track DEPS llctrack_likelihood llctrack_learn)
llctrack_module(eval DEPS llctrack_camera)
llctrack_module(experiment DEPS llctrack_synth llctrack_track llctrack_eval)

add_library(llctrack INTERFACE)
target_link_libraries(llctrack INTERFACE llctrack_util llctrack_mocap llctrack_camera llctrack_body
                      llctrack_render llctrack_learn llctrack_likelihood llctrack_synth
                      llctrack_track llctrack_eval llctrack_experiment)

# The command-line front end: one executable with subcommands (tools/*.cc).
file(GLOB LLCTRACK_TOOL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/*.cc)
add_executable(llctrack_cli ${LLCTRACK_TOOL_SOURCES})
set_target_properties(llctrack_cli PROPERTIES OUTPUT_NAME llctrack)
target_include_directories(llctrack_cli PRIVATE ${PROJECT_SOURCE_DIR}/tools)
target_compile_options(llctrack_cli PRIVATE ${LLCTRACK_WARNINGS})
target_link_libraries(llctrack_cli PRIVATE llctrack CLI11::CLI11)
# Shaders beside the binary, for the run-time lookup.
add_custom_command(TARGET llctrack_cli POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/shaders $<TARGET_FILE_DIR:llctrack_cli>/shaders)

if(LLCTRACK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One test binary per module: tests/<module>/*_test.cc.
  function(llctrack_module_tests name)
    file(GLOB test_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/${name}/*_test.cc)
    if(NOT test_srcs)
      return()
    endif()
    add_executable(${name}_test ${test_srcs} ${PROJECT_SOURCE_DIR}/tests/test_main.cc)
    target_include_directories(${name}_test PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
    target_compile_options(${name}_test PRIVATE ${LLCTRACK_WARNINGS})
    target_compile_definitions(${name}_test PRIVATE
      LLCTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      LLCTRACK_CLI="$<TARGET_FILE:llctrack_cli>")
    # Unit tests link only their module (and its dependencies) so a module's
    # tests build without the rest; the integration-level modules link all.
    if(name MATCHES "^(likelihood|synth|track|experiment|tools)$")
      target_link_libraries(${name}_test PRIVATE llctrack GTest::gtest GTest::gmock)
    else()
      target_link_libraries(${name}_test PRIVATE llctrack_${name} GTest::gtest GTest::gmock)
    endif()
    gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endfunction()
  foreach(m util mocap camera body render learn likelihood synth track eval experiment tools)
    llctrack_module_tests(${m})
  endforeach()
  if(TARGET tools_test)
    add_dependencies(tools_test llctrack_cli)
  endif()
  # A table of bad inputs for every command, each to be one line and exit 2
  # with nothing written and no input changed (tests/cli/bad_inputs.sh), as
  # 4 shards that ctest runs in parallel.
  foreach(shard RANGE 3)
    add_test(NAME BadInputsCli.Shard${shard}
      COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/bad_inputs.sh $<TARGET_FILE:llctrack_cli>
        ${PROJECT_SOURCE_DIR} "" ${shard}/4)
    set_tests_properties(BadInputsCli.Shard${shard} PROPERTIES TIMEOUT 1200)
  endforeach()
endif()

if(LLCTRACK_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB bench_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*_bench.cc)
    foreach(src ${bench_srcs})
      get_filename_component(bname ${src} NAME_WE)
      add_executable(${bname} ${src})
      target_link_libraries(${bname} PRIVATE llctrack benchmark::benchmark)
      target_compile_definitions(${bname} PRIVATE LLCTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    endforeach()
  endif()
endif()

if(LLCTRACK_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
