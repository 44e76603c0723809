# grancorr_sim: the Contact Dynamics simulator library, and grancorr-sim. Uses formats only.
add_library(grancorr_sim
  src/scene.cpp
  src/packing.cpp
  src/cell_list.cpp
  src/contacts.cpp
  src/nlgs.cpp
  src/clusters.cpp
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
target_link_libraries(grancorr_sim PUBLIC grancorr_formats grancorr_support Threads::Threads
                      PRIVATE GSL::gsl fmt::fmt tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
grancorr_warnings(grancorr_sim)
set_target_properties(grancorr_sim PROPERTIES EXPORT_NAME sim POSITION_INDEPENDENT_CODE ON)
add_executable(grancorr-sim src/main.cpp src/run_command.cpp src/sweep_command.cpp)
target_link_libraries(grancorr-sim PRIVATE grancorr_sim CLI11::CLI11 fmt::fmt)
grancorr_warnings(grancorr-sim)

install(TARGETS grancorr_sim grancorr-sim EXPORT grancorrTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
