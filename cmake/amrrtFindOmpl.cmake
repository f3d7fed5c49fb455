# Defines the INTERFACE target ompl::ompl around Debian's libompl.so.
#
# Why: OMPL 1.5's omplConfig.cmake sets variables only, and on Debian its
# OMPL_LIBRARIES names boost -dev libraries that libompl-dev does not depend on,
# so linking ${OMPL_LIBRARIES} fails. libompl.so already carries its runtime
# dependencies. OMPL 1.7+ exports ompl::ompl itself, hence the guard.
if(NOT TARGET ompl::ompl)
  find_package(ompl 1.5 REQUIRED)
  find_library(AMRRT_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIRS} NO_DEFAULT_PATH)
  if(NOT AMRRT_OMPL_LIBRARY)
    find_library(AMRRT_OMPL_LIBRARY NAMES ompl REQUIRED)
  endif()
  add_library(ompl::ompl INTERFACE IMPORTED)
  # SYSTEM: OMPL's headers warn under -Wpedantic, which would break -Werror builds.
  set_target_properties(ompl::ompl PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIR}"
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${AMRRT_OMPL_LIBRARY}")
endif()
