# One libFuzzer binary per parser (fuzz_target.hpp says what counts as a bug). Seeds:
# tests/fuzz/corpus/<name>/, or tests/data/{ntu,bvh} (scripts/fuzz.sh). Built only with -DOAD2D_FUZZ=ON by clang; run by scripts/fuzz.sh.
set(harnesses
  npy:oad2d_core
  npz:oad2d_core
  ntu_skeleton:oad2d_datasets
  bvh:oad2d_datasets
  humanml3d_text:oad2d_datasets
  manifest:oad2d_eval)
foreach(entry ${harnesses})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${lib})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
