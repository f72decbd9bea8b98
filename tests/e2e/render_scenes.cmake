# Renders the shipped synthetic scenes once for the end-to-end tests (a ctest
# fixture): each configs/synth/<name>.yaml with scene.markers on (so the same
# video serves the marker and the markerless backend), into SCENES/<name>/.
# A scene whose config and renderer sources (synth/) are unchanged is not
# rendered again: hashing the whole divelab binary instead would re-render
# every scene after any change anywhere (minutes per scene).
#   cmake -DDIVELAB=... -DSOURCE=... -DSCENES=... -P render_scenes.cmake
set(names forward_dive_pike forward_dive_tuck forward_layout_jump back_dive_pike forward_1_5_tuck
    forward_2_5_pike)
file(GLOB renderer_sources "${SOURCE}/synth/*.cc" "${SOURCE}/synth/*.h")
list(SORT renderer_sources)
set(binary_hash "")
foreach(source IN LISTS renderer_sources)
  file(SHA256 "${source}" h)
  string(APPEND binary_hash "${h}")
endforeach()
foreach(name IN LISTS names)
  file(READ "${SOURCE}/configs/synth/${name}.yaml" config)
  string(REPLACE "  markers: false" "  markers: true" config "${config}")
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
