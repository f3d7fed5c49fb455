function(amrrt_add_app name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE amrrt amrrt_warnings nlohmann_json::nlohmann_json)
endfunction()

amrrt_add_app(amrrt_scene)
