# libFuzzer targets (clang). The library itself is built with -fsanitize=fuzzer-no-link,address,undefined.
foreach(target freesurfer_surface freesurfer_curv freesurfer_annot freesurfer_label obj ply off csv gifti prepare)
  add_executable(fuzz_${target} fuzz_parsers.cpp)
  target_compile_definitions(fuzz_${target} PRIVATE FUZZ_${target})
  target_link_libraries(fuzz_${target} PRIVATE gcmap::gcmap)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
