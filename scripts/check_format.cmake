# The C++ sources follow .clang-format: `cmake -DCLANG_FORMAT=... -DROOT=... -P check_format.cmake`
# fails, listing the files and the first differences, when `clang-format --dry-run -Werror` does.
# Run by CTest as format.clang_format; fix with `clang-format -i` on the files listed.
if(NOT CLANG_FORMAT)
  message(FATAL_ERROR "clang-format not found (scripts/setup.sh installs Debian's clang-format)")
endif()
file(GLOB_RECURSE sources RELATIVE ${ROOT}
     ${ROOT}/src/*.cpp ${ROOT}/src/*.hpp ${ROOT}/integrators/*.cpp ${ROOT}/integrators/*.hpp
     ${ROOT}/problems/*.cpp ${ROOT}/problems/*.hpp ${ROOT}/tests/*.cpp ${ROOT}/tests/*.hpp
     ${ROOT}/bench/*.cpp ${ROOT}/bench/*.hpp)
list(LENGTH sources count)
if(count EQUAL 0)
  message(FATAL_ERROR "check_format: no sources found under ${ROOT}")
endif()
set(bad "")
foreach(f ${sources})
  execute_process(COMMAND ${CLANG_FORMAT} --style=file --dry-run -Werror ${f} WORKING_DIRECTORY ${ROOT}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    list(APPEND bad ${f})
    string(SUBSTRING "${err}" 0 600 first)
    message("${first}")
  endif()
endforeach()
if(bad)
  list(JOIN bad "\n  " listed)
  message(FATAL_ERROR "not formatted per .clang-format (clang-format -i these):\n  ${listed}")
endif()
message("check_format: ${count} files follow .clang-format")
