# Files whose points already carry divelab's landmark names.
landmarks:
  ear_r: ear_r
  shoulder_r: shoulder_r
  elbow_r: elbow_r
  wrist_r: wrist_r
  fingertip_r: fingertip_r
  shoulder_l: shoulder_l
  elbow_l: elbow_l
  wrist_l: wrist_l
  fingertip_l: fingertip_l
  hip_r: hip_r
  knee_r: knee_r
  ankle_r: ankle_r
  toe_r: toe_r
  knee_l: knee_l
  ankle_l: ankle_l
  toe_l: toe_l
