# Renders the shipped synthetic scenes once for the end-to-end tests (a ctest
# fixture): each configs/synth/<name>.yaml with scene.markers on (so the same
# video serves the marker and the markerless backend), into SCENES/<name>/.
# The four dives of the end-to-end analyses are rendered a second time with
# the diver drawn as a person (scene.figure: human, no markers), as
# human_<name>/: the markerless targets are measured on those, since a pose
# model's person detector does not take the capsule figure for a person.
# A scene whose config and renderer sources (synth/) are unchanged is not
# rendered again: hashing the whole divelab binary instead would re-render
# every scene after any change anywhere (minutes per scene).
#   cmake -DDIVELAB=... -DSOURCE=... -DSCENES=... -P render_scenes.cmake
set(names forward_dive_pike forward_dive_tuck forward_layout_jump back_dive_pike forward_1_5_tuck
    forward_2_5_pike human_forward_dive_pike human_forward_dive_tuck human_forward_layout_jump
    human_back_dive_pike)
file(GLOB renderer_sources "${SOURCE}/synth/*.cc" "${SOURCE}/synth/*.h")
list(SORT renderer_sources)
set(binary_hash "")
foreach(source IN LISTS renderer_sources)
  file(SHA256 "${source}" h)
  string(APPEND binary_hash "${h}")
endforeach()
foreach(name IN LISTS names)
  if(name MATCHES "^human_(.*)$")
    file(READ "${SOURCE}/configs/synth/${CMAKE_MATCH_1}.yaml" config)
    set(base "${CMAKE_MATCH_1}")
    string(REGEX REPLACE "\n  markers: [a-z]+[^\n]*" "\n  markers: false\n  figure: human" config
                         "${config}")
    if(NOT config MATCHES "figure: human")
      message(FATAL_ERROR "configs/synth/${base}.yaml has no scene.markers line")
    endif()
  else()
    file(READ "${SOURCE}/configs/synth/${name}.yaml" config)
    string(REPLACE "  markers: false" "  markers: true" config "${config}")
  endif()
  set(dir "${SCENES}/${name}")
  set(stamp "${dir}/rendered.stamp")
  string(SHA256 config_hash "${config}${binary_hash}")
  if(EXISTS "${stamp}")
    file(READ "${stamp}" old)
    if(old STREQUAL config_hash AND EXISTS "${dir}/video.mp4")
      message(STATUS "${name}: up to date")
      continue()
    endif()
  endif()
  file(REMOVE_RECURSE "${dir}")
  file(MAKE_DIRECTORY "${dir}")
  file(WRITE "${dir}/scene.yaml" "${config}")
  execute_process(COMMAND "${DIVELAB}" synth --config "${dir}/scene.yaml" --out "${dir}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "rendering ${name} failed: ${out}${err}")
  endif()
  file(WRITE "${stamp}" "${config_hash}")
  message(STATUS "${name}: rendered")
endforeach()
