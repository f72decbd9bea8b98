# Pose2Sim / OpenPose BODY_25 keypoints -> divelab's 16 landmarks.
# The sagittal model has one hip and one ear: the near (right) side's.
# BODY_25 has no finger keypoint: the fingertip extends the forearm by the
# hand's length (hand / forearm = 0.108 / 0.146 of stature, Winter's table).
landmarks:
  ear_r: REar
  shoulder_r: RShoulder
  elbow_r: RElbow
  wrist_r: RWrist
  fingertip_r: {along: [RElbow, RWrist, 1.74]}
  shoulder_l: LShoulder
  elbow_l: LElbow
  wrist_l: LWrist
  fingertip_l: {along: [LElbow, LWrist, 1.74]}
  hip_r: RHip
  knee_r: RKnee
  ankle_r: RAnkle
  toe_r: RBigToe
  knee_l: LKnee
  ankle_l: LAnkle
  toe_l: LBigToe
