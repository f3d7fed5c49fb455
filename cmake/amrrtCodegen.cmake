# Code-generation options of the project's own shared libraries, PRIVATE to them: nothing here
# reaches an INTERFACE property or the installed package, so a consumer's build needs none of it.
# Both let the library's calls to its own functions skip the PLT, which is exact because nothing
# interposes libamrrt's functions (a program defining one of them would not reach the library's
# internal calls). Figures, and what was measured and left out (LTO, hidden visibility):
# docs/benchmarks.md, "Code generation of the shared libraries".
#  -fno-semantic-interposition (GCC, clang): calls within one file may be inlined and bound directly.
#  -Wl,-Bsymbolic-functions: the linker binds the remaining calls between files directly.
include(CheckCXXCompilerFlag)
include(CheckCXXSourceCompiles)

check_cxx_compiler_flag(-fno-semantic-interposition AMRRT_HAVE_FNO_SEMANTIC_INTERPOSITION)
set(CMAKE_REQUIRED_LINK_OPTIONS -Wl,-Bsymbolic-functions)
check_cxx_source_compiles("int main() { return 0; }" AMRRT_HAVE_BSYMBOLIC_FUNCTIONS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)

function(amrrt_optimize_library target)
  get_target_property(type ${target} TYPE)
  if(NOT type STREQUAL "SHARED_LIBRARY")
    return()  # a static archive's code is bound in the user's link, whose options are the user's
  endif()
  if(AMRRT_HAVE_FNO_SEMANTIC_INTERPOSITION)
    target_compile_options(${target} PRIVATE -fno-semantic-interposition)
  endif()
  if(AMRRT_HAVE_BSYMBOLIC_FUNCTIONS)
    target_link_options(${target} PRIVATE -Wl,-Bsymbolic-functions)
  endif()
endfunction()
