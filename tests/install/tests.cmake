# The installed package (cmake/BerannInstall.cmake) and docs/embedding.md's example built
# against it. Not under the sanitizers: the installed libraries would carry ASan's symbols.
if(NOT BERANN_SANITIZE)
  add_test(NAME install.embedding_example_builds_and_renders
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_embed.sh ${CMAKE_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/install)
  set_tests_properties(install.embedding_example_builds_and_renders PROPERTIES LABELS gl TIMEOUT 300)
endif()
