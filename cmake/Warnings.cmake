# Project-wide warnings; -Werror when GRANCORR_WERROR (CI). Applied per target via grancorr_warnings().
function(grancorr_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                         -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
                         -Woverloaded-virtual -Wdouble-promotion -Wformat=2)
  # GCC 12 reports false -Wrestrict positives inside libstdc++ string concatenation at -O3
  # (GCC bug 105329); they are not in our code.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(GRANCORR_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# GCC 12 reports -Wmaybe-uninitialized inside libstdc++'s std::regex (the std::function members of
# a regex automaton state, <bits/regex_automaton.h>) when built -O1 with the sanitizers (the
# ci-sanitize preset): a known false positive of that compiler in a system header, which -Werror
# turns into a failed build. Every source file that uses std::regex is named here, from the
# CMakeLists.txt of its own directory (source properties are per directory); the warning stays on
# everywhere else.
function(grancorr_gcc_regex_workaround)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    set_property(SOURCE ${ARGN} APPEND PROPERTY COMPILE_OPTIONS -Wno-maybe-uninitialized)
  endif()
endfunction()

if(GRANCORR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(GRANCORR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "grancorr: GRANCORR_FUZZ needs clang (libFuzzer): configure with the 'fuzz' preset "
                        "or -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14")
  endif()
  # Coverage instrumentation for libFuzzer in every library; the fuzzer's main is linked into the
  # fuzz target alone (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

option(GRANCORR_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
if(GRANCORR_NATIVE)
  add_compile_options(-march=native)
endif()
