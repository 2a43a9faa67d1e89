# cmake -DSOURCE_DIR=<cpp folder> -DOUT=<file> -P write_commit.cmake
# Writes OUT, a C++ source file that gives the commit the build is made from: git's HEAD when git
# tracks SOURCE_DIR's cli/main.cpp, else "" (a source archive, no git). OUT is rewritten only when
# the commit changes, so a build after a new commit compiles this one small file again, nothing else.
set(commit "")
execute_process(COMMAND git -C "${SOURCE_DIR}" ls-files --error-unmatch cli/main.cpp
  RESULT_VARIABLE tracked OUTPUT_QUIET ERROR_QUIET)
if(tracked EQUAL 0)
  execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse HEAD
    RESULT_VARIABLE rc OUTPUT_VARIABLE head OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(rc EQUAL 0 AND head MATCHES "^[0-9a-f]+$")
    set(commit "${head}")
  endif()
endif()
set(text "// Written by the build (cmake/write_commit.cmake): the commit this build is made from, \"\" when unknown.\nnamespace flexarm::cli {\nconst char* source_commit() { return \"${commit}\"; }\n}  // namespace flexarm::cli\n")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
