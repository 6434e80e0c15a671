# caustics_embed_files(<out.cpp> ROOT <dir> NAMESPACE <ns> SYMBOL <name> FILES <files...>)
# Embeds text files in the binary (shaders, built-in scenes), so that it runs from any folder
# and on a machine without the sources.
function(caustics_embed_files OUTPUT)
  cmake_parse_arguments(ARG "" "ROOT;NAMESPACE;SYMBOL" "FILES" ${ARGN})
  add_custom_command(
    OUTPUT ${OUTPUT}
    COMMAND ${CMAKE_COMMAND} -DROOT=${ARG_ROOT} -DOUTPUT=${OUTPUT} "-DFILES=${ARG_FILES}"
            -DNAMESPACE=${ARG_NAMESPACE} -DSYMBOL=${ARG_SYMBOL}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    DEPENDS ${ARG_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    COMMENT "Embedding ${ARG_SYMBOL}"
    VERBATIM)
endfunction()
