# Renders the shipped synthetic scenes once for the end-to-end tests (a ctest
# fixture): each configs/synth/<name>.yaml drawn as capsules with markers on
# (so the same video serves the marker and the markerless backend), into
# SCENES/<name>/; and the four dives of the end-to-end analyses a second time
# with the diver drawn as a person (scene.figure: human, no markers), into
# SCENES/human_<name>/, on which the markerless targets are measured: the
# pose model reads a person closer than capsules; and fault_<cause>/, the
# person-drawn forward pike with one fault (below); and timing_ankle_late/,
# the same pike with its ankle extension 0.04 s late (motion.ankle_delay_s),
# whose best re-timing is known; and proportions_pike/, the same pike with a
# body built unlike the average (athlete.proportions), for the stature scale;
# and human_dry_land_jump/, a countermovement jump in a gym (dive.surface:
# floor) drawn as a person; and lowres_forward_2_5_pike/, the 2 1/2 pike at
# 456x256 and 25 fps, blurred, panning and zooming, no board tag, drawn as a
# person; and
# panning_forward_dive_pike/, the person-drawn pike filmed panning and
# zooming; and the two practices (below).
# A scene whose config and renderer sources (synth/) are unchanged is not
# rendered again: hashing the whole divelab binary instead would re-render
# every scene after any change anywhere (minutes per scene).
#   cmake -DDIVELAB=... -DSOURCE=... -DSCENES=... -P render_scenes.cmake
set(names forward_dive_pike forward_dive_tuck forward_layout_jump back_dive_pike forward_1_5_tuck
    forward_2_5_pike human_forward_dive_pike human_forward_dive_tuck human_forward_layout_jump
    human_back_dive_pike fault_short fault_long fault_far fault_close timing_ankle_late
    proportions_pike human_dry_land_jump lowres_forward_2_5_pike panning_forward_dive_pike)
file(GLOB renderer_sources "${SOURCE}/synth/*.cc" "${SOURCE}/synth/*.h")
list(SORT renderer_sources)
set(binary_hash "")
foreach(source IN LISTS renderer_sources)
  file(SHA256 "${source}" h)
  string(APPEND binary_hash "${h}")
endforeach()
# Renders one scene's config into SCENES/<name>/ unless its stamp (the
# config and the renderer's sources) says it is already there.
function(render_once name config)
  set(dir "${SCENES}/${name}")
  set(stamp "${dir}/rendered.stamp")
  string(SHA256 config_hash "${config}${binary_hash}")
  if(EXISTS "${stamp}")
    file(READ "${stamp}" old)
    if(old STREQUAL config_hash)
      message(STATUS "${name}: up to date")
      return()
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
endfunction()
foreach(name IN LISTS names)
  if(name MATCHES "^human_(.*)$")
    file(READ "${SOURCE}/configs/synth/${CMAKE_MATCH_1}.yaml" config)
    set(figure human)
    set(markers false)
  elseif(name MATCHES "^fault_(.*)$")
    # The demo's forward pike with one fault made from a cause the rule base
    # names: too little take-off angular momentum (short of vertical), too
    # much (long), too much lean out over the recoil (far), a lean back
    # (close).
    set(fault "${CMAKE_MATCH_1}")
    file(READ "${SOURCE}/configs/synth/forward_dive_pike.yaml" config)
    set(figure human)
    set(markers false)
    set(am "takeoff_angular_momentum_kg_m2_per_s: ")
    set(lean "takeoff_lean_deg: ")
    if(fault STREQUAL "short")
      set(from "${am}[0-9.]+")
      set(to "${am}12")
    elseif(fault STREQUAL "long")
      set(from "${am}[0-9.]+")
      set(to "${am}26")
    elseif(fault STREQUAL "far")
      set(from "${lean}[-0-9.]+")
      set(to "${lean}50")
    else()
      set(from "${lean}[-0-9.]+")
      set(to "${lean}-10")
    endif()
    string(REGEX REPLACE "${from}" "${to}" config "${config}")
    if(NOT config MATCHES "${to} ")
      message(FATAL_ERROR "fault_${fault}: no '${from}' in configs/synth/forward_dive_pike.yaml")
    endif()
  elseif(name STREQUAL "timing_ankle_late")
    file(READ "${SOURCE}/configs/synth/forward_dive_pike.yaml" config)
    set(figure human)
    set(markers false)
    string(REPLACE "\n  takeoff_lean_deg:" "\n  ankle_delay_s: 0.04\n  takeoff_lean_deg:" config
                   "${config}")
    if(NOT config MATCHES "ankle_delay_s: 0.04")
      message(FATAL_ERROR "timing_ankle_late: no takeoff_lean_deg in configs/synth/forward_dive_pike.yaml")
    endif()
  elseif(name STREQUAL "panning_forward_dive_pike")
    # The person-drawn forward pike filmed by a camera that pans right at
    # 4 deg/s and zooms in by 8 % a second (scene.camera_path).
    file(READ "${SOURCE}/configs/synth/forward_dive_pike.yaml" config)
    set(figure human)
    set(markers false)
    string(REPLACE "\n  tilt_deg: 0" "\n  tilt_deg: 0\n  camera_path: {pan_deg_per_s: 4, zoom_per_s: 0.08}"
                   config "${config}")
    if(NOT config MATCHES "camera_path: ")
      message(FATAL_ERROR "panning_forward_dive_pike: no tilt_deg: 0 in configs/synth/forward_dive_pike.yaml")
    endif()
  elseif(name STREQUAL "lowres_forward_2_5_pike")
    # The forward 2 1/2 pike as broadcast or an old phone gives it: 456x256
    # at 25 fps (about 30 deg of turn a frame in the somersaults), a shutter
    # open 12 ms (motion blur), the tags too small to read (7-10 px), the
    # camera panning 4 deg/s and zooming in 8 % a second, no tag on the
    # board (its end is followed in the picture).
    file(READ "${SOURCE}/configs/synth/forward_2_5_pike.yaml" config)
    set(figure human)
    set(markers false)
    foreach(pair "width: 1280|width: 456" "height: 720|height: 256"
                 "focal_px: 1400 |focal_px: 499 " "sample_rate_hz: 60 |sample_rate_hz: 25 "
                 "exposure_s: 0.002|exposure_s: 0.012" "blur_samples: 2|blur_samples: 6")
      string(REPLACE "|" ";" pair "${pair}")
      list(GET pair 0 from)
      list(GET pair 1 to)
      string(REPLACE "\n  ${from}" "\n  ${to}" config "${config}")
      if(NOT config MATCHES "\n  ${to}")
        message(FATAL_ERROR "lowres_forward_2_5_pike: no '${from}' in configs/synth/forward_2_5_pike.yaml")
      endif()
    endforeach()
    string(REPLACE "\n  tilt_deg: 0" "\n  tilt_deg: 0\n  camera_path: {pan_deg_per_s: 4, zoom_per_s: 0.08}"
                   config "${config}")
    if(NOT config MATCHES "camera_path: ")
      message(FATAL_ERROR "lowres_forward_2_5_pike: no tilt_deg: 0 in configs/synth/forward_2_5_pike.yaml")
    endif()
    string(REGEX REPLACE "\n    board_tag: true[^\n]*" "\n    board_tag: false" config "${config}")
    if(NOT config MATCHES "board_tag: false")
      message(FATAL_ERROR "lowres_forward_2_5_pike: no board_tag: true in configs/synth/forward_2_5_pike.yaml")
    endif()
  elseif(name STREQUAL "proportions_pike")
    # Legs 5 % longer, trunk and arms 5 % shorter than the average's at the
    # same 1.75 m: the ankle-to-shoulder chain 1.3 % long.
    file(READ "${SOURCE}/configs/synth/forward_dive_pike.yaml" config)
    set(figure human)
    set(markers false)
    string(REPLACE "\n  height_m: 1.75" "\n  height_m: 1.75\n  proportions: {legs: 1.05, trunk: 0.95, arms: 0.95}"
                   config "${config}")
    if(NOT config MATCHES "proportions: ")
      message(FATAL_ERROR "proportions_pike: no height_m: 1.75 in configs/synth/forward_dive_pike.yaml")
    endif()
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
  render_once(${name} "${config}")
endforeach()

# The practice (configs/synth/practice.yaml): three minutes at 60 fps, five
# dives among a balk, people climbing out and walking on the deck, into
# SCENES/practice/; and each of its dives rendered alone in the same picture
# at the same rate, into SCENES/practice_alone_<k>/ (k from 1), against which
# the practice's analyses are compared.
# The dry-land session (configs/synth/dry_land_practice.yaml): a minute at
# 60 fps, three jumps from the floor among a balk and people walking, into
# SCENES/dry_land_practice/.
file(READ "${SOURCE}/configs/synth/dry_land_practice.yaml" dry_land_practice)
string(REPLACE "config: " "config: ${SOURCE}/configs/synth/" dry_land_practice
               "${dry_land_practice}")
render_once(dry_land_practice "${dry_land_practice}")
file(READ "${SOURCE}/configs/synth/practice.yaml" practice)
string(REPLACE "config: " "config: ${SOURCE}/configs/synth/" practice_here "${practice}")
render_once(practice "${practice_here}")
string(FIND "${practice}" "\nscene:" scene_at)
string(SUBSTRING "${practice}" ${scene_at} -1 practice_scene)
string(REGEX MATCH "rate_hz: ([0-9]+)" _ "${practice}")
set(practice_rate "${CMAKE_MATCH_1}")
string(REGEX MATCHALL "config: [a-z0-9_]+\\.yaml" practice_dives "${practice}")
set(k 0)
foreach(entry IN LISTS practice_dives)
  math(EXPR k "${k} + 1")
  string(REPLACE "config: " "" dive_file "${entry}")
  file(READ "${SOURCE}/configs/synth/${dive_file}" dive)
  string(FIND "${dive}" "\nscene:" at)
  string(SUBSTRING "${dive}" 0 ${at} dive)
  string(REGEX REPLACE "sample_rate_hz: [0-9]+" "sample_rate_hz: ${practice_rate}" dive "${dive}")
  render_once(practice_alone_${k} "${dive}${practice_scene}")
endforeach()
