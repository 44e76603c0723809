# The source revision is recorded in every output file. It is regenerated at build time (not only at
# configure time) so that a commit after configuration is not misreported.
set(GRANCORR_REVISION_CPP ${CMAKE_BINARY_DIR}/generated/revision.cpp)
add_custom_target(grancorr_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${GRANCORR_REVISION_CPP}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/WriteRevision.cmake
  BYPRODUCTS ${GRANCORR_REVISION_CPP}
  COMMENT "Recording source revision")
