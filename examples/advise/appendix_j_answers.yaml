# The thesis's sample consultation (appendix J) as an answers file:
# a forward tuck dive entering far from the board, with a twist at entry.
#   divelab advise --answers examples/advise/appendix_j_answers.yaml --out out/advice
faults: [far, twist]
answers:
  # dive position
  layout_position: no
  pike_position: no
  tuck_position: yes
  # far from the board: approach
  approach_leans_forward: no
  approach_shoulders_drop: no
  approach_head_drops: no
  approach_smooth: yes
  hurdle_lands_near_tip: yes
  # far from the board: hurdle
  press_leg_extends: yes
  hurdle_knee_low: yes
  more_after_far: yes
  # twist at entry
  takeoff_aligned: yes
  hurdle_lands_centre: yes
  arm_swing_symmetric: yes
  aerial_symmetric: yes
  entry_alignment: no
  kickout_legs_together: no
  more_after_twist: no
