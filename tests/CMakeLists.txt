# Area tests live beside their areas (lib/supertwist/<area>/test). This folder holds the shared
# test support and the whole-product tests (installed package, CLI, integration).
add_test(NAME install.consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/install_consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.cmake)
set_tests_properties(install.consumer PROPERTIES LABELS "integration" TIMEOUT 300)
