# Every part of the library has an umbrella header include/daectl/<part>.hpp that includes each
# API header of include/daectl/<part>/ (those outside detail/ folders) and no private one, so a
# user who wants one include per part gets all of it and nothing that is not API.
#
#   cmake -DINCLUDE_DIR=<repo>/include -P check_umbrella_headers.cmake
#
# Fails naming each umbrella that is missing, each header it leaves out and each private header
# it includes.

if(NOT INCLUDE_DIR)
  message(FATAL_ERROR "check_umbrella_headers: pass -DINCLUDE_DIR=<repository>/include")
endif()

set(_root "${INCLUDE_DIR}/daectl")
file(GLOB _entries LIST_DIRECTORIES true RELATIVE "${_root}" "${_root}/*")
set(_problems "")
foreach(_part IN LISTS _entries)
  if(NOT IS_DIRECTORY "${_root}/${_part}")
    continue()
  endif()
  set(_umbrella "${_root}/${_part}.hpp")
  if(NOT EXISTS "${_umbrella}")
    string(APPEND _problems "  include/daectl/${_part}.hpp is missing (the umbrella of include/daectl/${_part}/)\n")
    continue()
  endif()
  file(READ "${_umbrella}" _text)
  file(GLOB_RECURSE _headers RELATIVE "${_root}" "${_root}/${_part}/*.hpp")
  list(SORT _headers)
  foreach(_header IN LISTS _headers)
    string(FIND "${_text}" "#include \"daectl/${_header}\"" _at)
    if(_header MATCHES "/detail/")
      if(NOT _at EQUAL -1)
        string(APPEND _problems "  include/daectl/${_part}.hpp includes the private header daectl/${_header}\n")
      endif()
    elseif(_at EQUAL -1)
      string(APPEND _problems "  include/daectl/${_part}.hpp does not include daectl/${_header}\n")
    endif()
  endforeach()
endforeach()

if(_problems)
  message(FATAL_ERROR "umbrella headers out of date:\n${_problems}")
endif()
message(STATUS "every part's umbrella header includes each of its API headers and no private one")
