# Renders the shipped synthetic scenes once for the end-to-end tests (a ctest
# fixture): each configs/synth/<name>.yaml drawn as capsules with markers on
# (so the same video serves the marker and the markerless backend), into
# SCENES/<name>/; and the four dives of the end-to-end analyses a second time
# with the diver drawn as a person (scene.figure: human, no markers), into
# SCENES/human_<name>/, on which the markerless targets are measured: the
# pose model reads a person closer than capsules.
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
    set(figure human)
    set(markers false)
  else()
    file(READ "${SOURCE}/configs/synth/${name}.yaml" config)
    set(figure capsule)
    set(markers true)
  endif()
  string(REGEX REPLACE "\n  figure: [^\n]*(\n +#[^\n]*)*" "" config "${config}")
  string(REGEX REPLACE "\n  markers: [a-z]+[^\n]*" "\n  markers: ${markers}\n  figure: ${figure}"
                       config "${config}")
  if(NOT config MATCHES "figure: ${figure}")
    message(FATAL_ERROR "configs/synth for ${name} has no scene.markers line")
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
