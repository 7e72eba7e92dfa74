# Writes OUTPUT, a C++ file defining paprsek::FUNCTION() (default: embeddedDefaultScene) as the
# bytes of INPUT.
if(NOT FUNCTION)
  set(FUNCTION embeddedDefaultScene)
endif()
file(READ ${INPUT} hex HEX)
string(LENGTH "${hex}" len)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
file(WRITE ${OUTPUT}
  "// Generated from ${INPUT}; do not edit.\n#include <string>\n"
  "namespace paprsek {\nnamespace { const unsigned char kBytes[] = {${bytes}}; }\n"
  "const std::string& ${FUNCTION}() {\n"
  "  static const std::string s(reinterpret_cast<const char*>(kBytes), sizeof kBytes);\n"
  "  return s;\n}\n}  // namespace paprsek\n")
