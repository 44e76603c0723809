# grancorr_sim: the Contact Dynamics simulator library, and grancorr-sim. Uses formats and support only.
# Public headers (installed): include/grancorr/sim. Private headers live beside their sources in
# src/ (src/detect: finding the contacts, src/solve: solving them) and are included relative to
# src/; the tests add that path too (tests/sim/CMakeLists.txt), installed users do not see it.
add_library(grancorr_sim
  src/scene.cpp
  src/packing.cpp
  src/detect/cell_list.cpp
  src/detect/build_contacts.cpp
  src/solve/contact_rows.cpp
  src/solve/sweep_order.cpp
  src/solve/packed_cluster.cpp
  src/solve/nlgs.cpp
  src/solve/clusters.cpp
  src/solve/first_round.cpp
  src/solve/active_set.cpp
  src/solve/cluster_solves.cpp
  src/solve/solve_step.cpp
  src/stepper.cpp
  src/observables.cpp
  src/recorder.cpp
  src/checkpoint.cpp
  src/sweep.cpp
)
add_library(grancorr::sim ALIAS grancorr_sim)
target_include_directories(grancorr_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(grancorr_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(grancorr_sim PUBLIC grancorr_formats grancorr_support Threads::Threads
                      PRIVATE GSL::gsl fmt::fmt tomlplusplus::tomlplusplus)
grancorr_warnings(grancorr_sim)
set_target_properties(grancorr_sim PROPERTIES EXPORT_NAME sim POSITION_INDEPENDENT_CODE ON)
add_executable(grancorr-sim src/main.cpp src/run_command.cpp src/sweep_command.cpp)
target_link_libraries(grancorr-sim PRIVATE grancorr_sim CLI11::CLI11 fmt::fmt GSL::gsl)
grancorr_warnings(grancorr-sim)

install(TARGETS grancorr_sim grancorr-sim EXPORT grancorrTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
