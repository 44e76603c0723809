# grancorr_support: low-level machinery shared by sim and analyze (never by formats, which depends
# on nothing of ours): invariant assertions, and the thread team, MPI world, child processes,
# progress line and block statistics that both halves use, each once. A static library (PIC, as
# the others) so that sim and analyze carry their own copy of only what they use.
add_library(grancorr_support STATIC
  src/worker_team.cpp
  src/block_statistics.cpp
  src/mpi_world.cpp
  src/child_process.cpp
  src/progress_line.cpp
)
add_library(grancorr::support ALIAS grancorr_support)
target_include_directories(grancorr_support PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(grancorr_support PUBLIC cxx_std_20)
# MPI only inside mpi_world.cpp (GRANCORR_HAVE_MPI): callers need neither mpi.h nor #if.
target_link_libraries(grancorr_support PUBLIC Threads::Threads PRIVATE grancorr_mpi)
# GRANCORR_ASSERT checks in Debug and sanitize builds; release compiles it away.
target_compile_definitions(grancorr_support PUBLIC
  $<$<OR:$<CONFIG:Debug>,$<BOOL:${GRANCORR_SANITIZE}>>:GRANCORR_ENABLE_ASSERT=1>)
grancorr_warnings(grancorr_support)
set_target_properties(grancorr_support PROPERTIES EXPORT_NAME support POSITION_INDEPENDENT_CODE ON)
install(TARGETS grancorr_support EXPORT grancorrTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
