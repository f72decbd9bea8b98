# A Plug-in-Gait-style marker set (3-D, e.g. a TRC from a marker system) ->
# divelab's 16 landmarks, projected onto the plane of the dive.
# Joint centres: in a side view the lateral markers (SHO, ELB, KNE, ANK) lie
# over their joint centres, so they are used directly; the wrist is the mean
# of the two wrist-bar markers; the head's side is the mean of the front and
# back head markers; the hip joint centre comes from the four pelvis markers
# by Harrington et al. (2007) (see README); the fingertip extends the line
# from the wrist through the knuckle marker (FIN, on the 2nd metacarpal head,
# at 0.57 of the hand's length).
landmarks:
  ear_r: {mean: [RFHD, RBHD]}
  shoulder_r: RSHO
  elbow_r: RELB
  wrist_r: {mean: [RWRA, RWRB]}
  fingertip_r: {along: [RWRA, RFIN, 1.75]}
  shoulder_l: LSHO
  elbow_l: LELB
  wrist_l: {mean: [LWRA, LWRB]}
  fingertip_l: {along: [LWRA, LFIN, 1.75]}
  hip_r: {harrington_hip: right, markers: [RASI, LASI, RPSI, LPSI]}
  knee_r: RKNE
  ankle_r: RANK
  toe_r: RTOE
  knee_l: LKNE
  ankle_l: LANK
  toe_l: LTOE
