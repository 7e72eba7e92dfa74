# Writes OUTPUT, a C++ file defining paprsek::viewer::kDisplayVertexShader and
# kDisplayFragmentShader as the text of VERTEX and FRAGMENT, so the viewer needs no files at
# run time.
file(READ ${VERTEX} vert)
file(READ ${FRAGMENT} frag)
file(WRITE ${OUTPUT}
  "// Generated from shaders/display.vert and shaders/display.frag; do not edit.\n"
  "namespace paprsek::viewer {\n"
  "extern const char* const kDisplayVertexShader = R\"glsl(${vert})glsl\";\n"
  "extern const char* const kDisplayFragmentShader = R\"glsl(${frag})glsl\";\n"
  "}  // namespace paprsek::viewer\n")
