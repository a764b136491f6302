# Common compile settings for every gradeflow target.
set(GRADEFLOW_WARNINGS
  -Wall -Wextra -Wpedantic -Wshadow -Woverloaded-virtual -Wnon-virtual-dtor
  -Wsign-compare -Wconversion -Wno-sign-conversion -Wimplicit-fallthrough)

set(GRADEFLOW_SANITIZE_FLAGS "")
if(GRADEFLOW_SANITIZE)
  string(REPLACE ";" "," _san "${GRADEFLOW_SANITIZE}")
  set(GRADEFLOW_SANITIZE_FLAGS -fsanitize=${_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_compile_options(${GRADEFLOW_SANITIZE_FLAGS})
  add_link_options(${GRADEFLOW_SANITIZE_FLAGS})
endif()

# gradeflow_target(NAME): apply warnings (and -Werror when asked) to a target.
function(gradeflow_target name)
  target_compile_options(${name} PRIVATE ${GRADEFLOW_WARNINGS})
  if(GRADEFLOW_WERROR)
    target_compile_options(${name} PRIVATE -Werror)
  endif()
endfunction()
