# Code-generation options of the project's own libraries (never of their consumers: nothing here
# reaches an INTERFACE property or the installed package). Figures: docs/benchmarks.md, "Build options".
#
# amrrt_optimize_library(target) applies, PRIVATE to the target:
#  -fno-semantic-interposition (GCC, clang): a shared library's calls to its own functions may be
#    inlined and bound directly instead of through the PLT, as if no other object could interpose
#    them. Exact: nothing interposes libamrrt's symbols (a program that did would get the library's
#    own definition for calls from inside it).
#  Interprocedural optimisation (AMRRT_ENABLE_IPO, Release only, shared libraries only): a static
#    archive of LTO objects would need the same compiler and LTO at the user's link step.
include(CheckCXXCompilerFlag)
include(CheckIPOSupported)

check_cxx_compiler_flag(-fno-semantic-interposition AMRRT_HAVE_FNO_SEMANTIC_INTERPOSITION)
option(AMRRT_ENABLE_IPO "Link-time optimisation of the shared libraries in Release builds" OFF)
if(AMRRT_ENABLE_IPO)
  check_ipo_supported(RESULT amrrt_ipo_supported OUTPUT amrrt_ipo_output LANGUAGES CXX)
  if(NOT amrrt_ipo_supported)
    message(STATUS "amrrt: link-time optimisation not supported, off: ${amrrt_ipo_output}")
  endif()
endif()

function(amrrt_optimize_library target)
  get_target_property(type ${target} TYPE)
  if(NOT type STREQUAL "SHARED_LIBRARY")
    return()  # both options concern a shared object's own symbols and its link
  endif()
  if(AMRRT_HAVE_FNO_SEMANTIC_INTERPOSITION)
    target_compile_options(${target} PRIVATE -fno-semantic-interposition)
  endif()
  if(AMRRT_ENABLE_IPO AND amrrt_ipo_supported)
    set_property(TARGET ${target} PROPERTY INTERPROCEDURAL_OPTIMIZATION_RELEASE ON)
  endif()
endfunction()
