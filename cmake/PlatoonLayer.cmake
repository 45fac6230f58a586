# platoon_layer(NAME LAYERS lower... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...] [APART])
#
# One library target per layer (platoon_<NAME>, exported as platoon::<NAME>) built from
# src/<NAME>/*.cc. Dependencies point one way: a layer links the layers listed in LAYERS and,
# while building, sees the headers of exactly those layers and its own. Each layer gets a
# staged include root in the build tree whose platoon/ folder links only to the allowed
# include/platoon/<layer> folders, so a wrong-way #include fails to compile. An APART layer
# (mpi) stays out of platoon::platoon and the installed package: only its users link it.
function(platoon_layer name)
  cmake_parse_arguments(ARG "APART" "" "LAYERS;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  set(target platoon_${name})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cc)
  add_library(${target} ${sources})
  add_library(platoon::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME platoon_${name})
  set(stage ${PROJECT_BINARY_DIR}/layer-include/${name})
  file(MAKE_DIRECTORY ${stage}/platoon)
  foreach(layer IN LISTS ARG_LAYERS name)
    if(NOT EXISTS ${stage}/platoon/${layer})
      file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/platoon/${layer} ${stage}/platoon/${layer}
           SYMBOLIC)
    endif()
  endforeach()
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${stage}>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set(layer_targets)
  foreach(layer IN LISTS ARG_LAYERS)
    list(APPEND layer_targets platoon_${layer})
  endforeach()
  target_link_libraries(${target} PUBLIC ${layer_targets} ${ARG_PUBLIC_LIBS}
                                  PRIVATE ${ARG_PRIVATE_LIBS} $<BUILD_INTERFACE:platoon_warnings>
                                          $<BUILD_INTERFACE:platoon_instrument>)
  if(PLATOON_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
  if(NOT ARG_APART)
    set_property(GLOBAL APPEND PROPERTY PLATOON_LAYER_TARGETS ${target})
  endif()
endfunction()
