# Project-wide warning set, applied per target with wheelload_warnings(target).
function(wheelload_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion -Wdouble-promotion)
endfunction()
