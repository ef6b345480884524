find_package(GTest REQUIRED)
include(GoogleTest)

# Interop tests compare against numpy / scikit-learn. They need Debian's python3 with
# python3-numpy (setup installs it); a PATH python without numpy (pyenv, venv) is skipped over.
set(OAD2D_TEST_PYTHON "")
foreach(candidate /usr/bin/python3 python3)
  find_program(_py NAMES ${candidate} NO_CACHE)
  if(_py)
    execute_process(COMMAND ${_py} -c "import numpy" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
    if(_rc EQUAL 0)
      set(OAD2D_TEST_PYTHON ${_py})
      break()
    endif()
  endif()
  unset(_py)
endforeach()
if(NOT OAD2D_TEST_PYTHON)
  message(STATUS "oad2d: no python3 with numpy found; numpy interop tests will skip")
endif()

add_library(oad2d_test_support STATIC support/test_support.cpp)
target_include_directories(oad2d_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(oad2d_test_support PUBLIC oad2d_core GTest::gtest)
target_compile_definitions(oad2d_test_support PRIVATE
  OAD2D_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  OAD2D_TEST_BINARY_DIR="${CMAKE_BINARY_DIR}"
  OAD2D_TEST_PYTHON="${OAD2D_TEST_PYTHON}"
  OAD2D_TEST_CLI="$<TARGET_FILE:oad2d_cli>")

oad2d_test(core LIBS oad2d_core)
oad2d_test(skeleton LIBS oad2d_skeleton)
oad2d_test(eval LIBS oad2d_eval)
oad2d_test(alerts LIBS oad2d_alerts)
# Suites whose stage has a trainer in src/train/ test it too, so they link oad2d_train.
oad2d_test(language LIBS oad2d_language oad2d_train oad2d_synth)
oad2d_test(motion LIBS oad2d_motion)
oad2d_test(datasets LIBS oad2d_datasets)
oad2d_test(synth LIBS oad2d_synth)
oad2d_test(nn LIBS oad2d_nn)
oad2d_test(tokens LIBS oad2d_tokens oad2d_train)
oad2d_test(vision LIBS oad2d_vision)
oad2d_test(trajectory LIBS oad2d_trajectory oad2d_train)
oad2d_test(detect LIBS oad2d_detect oad2d_train oad2d_synth oad2d_eval)
oad2d_test(lift LIBS oad2d_lift oad2d_synth)
oad2d_test(pipeline LIBS oad2d_pipeline oad2d_synth oad2d_eval)
oad2d_test(cli LIBS oad2d_core)
# Several ranks on loopback: c10d groups in threads, and the CLI's trainers and eval-videos
# under scripts/launch.sh.
oad2d_test(distributed LIBS oad2d_nn oad2d_tokens oad2d_train)
# Suites with CLI tests need the binary built first.
foreach(suite test_cli test_motion test_datasets test_synth test_vision test_tokens test_language
    test_trajectory test_detect test_lift test_pipeline test_distributed)
  if(TARGET ${suite})
    add_dependencies(${suite} oad2d_cli)
  endif()
endforeach()

# The module graph of docs/architecture.md: no runtime module includes datasets/, synth/ or
# train/, no public header includes torch (scripts/check_deps.py). Plus proof that the check
# fails on a forbidden edge (a scratch tree it is pointed at).
add_test(NAME dependency_check COMMAND python3 ${CMAKE_SOURCE_DIR}/scripts/check_deps.py ${CMAKE_SOURCE_DIR})
add_test(NAME dependency_check_fails_on_forbidden_edges
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_check_deps.py ${CMAKE_SOURCE_DIR}/scripts/check_deps.py)

# No function in src/pipeline, src/lift or src/detect longer than 80 lines (issue #13).
add_test(NAME build_clips_script
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_build_clips.sh ${CMAKE_SOURCE_DIR}/benchmarks/build_clips.sh)
add_test(NAME function_length_check COMMAND python3 ${CMAKE_SOURCE_DIR}/scripts/check_function_length.py ${CMAKE_SOURCE_DIR})
add_test(NAME function_length_check_fails_on_long_functions
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_check_function_length.py ${CMAKE_SOURCE_DIR}/scripts/check_function_length.py)

# find_package(oad2d) from a separate consumer project, against a staged install of this build.
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DBINARY_DIR=${CMAKE_BINARY_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 600)
