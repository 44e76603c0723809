# grancorr_formats: the H5MD trajectory and results formats, the sweep manifest, and the
# Lees–Edwards geometry they mean. Depends on nothing of ours.
add_library(grancorr_formats
  src/lees_edwards.cpp
  src/trajectory.cpp
  src/h5.cpp
  src/trajectory_writer.cpp
  src/trajectory_reader.cpp
  src/results_file.cpp
  src/results_io.cpp
  src/results/corr_results.cpp
  src/results/xi_results.cpp
  src/results/aniso_results.cpp
  src/results/forces_results.cpp
  src/results/batch_results.cpp
  src/sweep_manifest.cpp
  ${GRANCORR_REVISION_CPP}
)
add_dependencies(grancorr_formats grancorr_revision)
add_library(grancorr::formats ALIAS grancorr_formats)
target_include_directories(grancorr_formats PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(grancorr_formats PUBLIC grancorr_hdf5 PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
target_compile_features(grancorr_formats PUBLIC cxx_std_20)
grancorr_warnings(grancorr_formats)
set_target_properties(grancorr_formats PROPERTIES EXPORT_NAME formats POSITION_INDEPENDENT_CODE ON)

install(TARGETS grancorr_formats EXPORT grancorrTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
