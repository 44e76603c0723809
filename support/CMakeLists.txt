# grancorr_support: low-level machinery shared by sim and analyze (never by formats, which depends
# on nothing of ours): invariant assertions, and the thread team, MPI world, child processes,
# progress line and block statistics that both halves use.
add_library(grancorr_support INTERFACE)
add_library(grancorr::support ALIAS grancorr_support)
target_include_directories(grancorr_support INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# GRANCORR_ASSERT checks in Debug and sanitize builds; release compiles it away.
target_compile_definitions(grancorr_support INTERFACE
  $<$<OR:$<CONFIG:Debug>,$<BOOL:${GRANCORR_SANITIZE}>>:GRANCORR_ENABLE_ASSERT=1>)
set_target_properties(grancorr_support PROPERTIES EXPORT_NAME support)
install(TARGETS grancorr_support EXPORT grancorrTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
