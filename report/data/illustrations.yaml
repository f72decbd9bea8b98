# The ideal positions the glossary's `illustration` ids name, as joint angles
# for the report's stick figures (one SVG per id). The angles are this
# project's reading of each glossary definition, in the kinematics stage's
# conventions (README, "Angle conventions"):
#   trunk_deg     trunk from vertical, positive leaning forward (the figure faces right)
#   head_deg      head relative to the trunk line, positive forward (chin down)
#   shoulder_deg  arm from the trunk line: 0 along the body, 90 forward horizontal, 180 overhead
#   elbow_deg     180 straight
#   hip_deg       trunk to thigh, 180 straight, smaller flexed
#   knee_deg      180 straight
#   ankle_deg     shank to foot, about 90 standing, larger with the toes pointed
# `near` is the near-side limb pair, `far` the far side when it differs (drawn
# lighter); an omitted far side copies the near one. `caption` says what the
# drawing shows. `ground: board` draws the board under the feet.
illustrations:
  ideal_approach:
    caption: Walking tall along the board, arms hanging straight and swinging a little.
    ground: board
    trunk_deg: 0
    head_deg: 0
    near: {shoulder_deg: 15, elbow_deg: 175, hip_deg: 160, knee_deg: 175, ankle_deg: 95}
    far: {shoulder_deg: -15, elbow_deg: 175, hip_deg: 195, knee_deg: 170, ankle_deg: 110}
  ideal_arm_swing:
    caption: The arm lift of the swing, arms straight rising in front while the legs extend.
    ground: board
    trunk_deg: 10
    head_deg: 0
    near: {shoulder_deg: 100, elbow_deg: 180, hip_deg: 160, knee_deg: 150, ankle_deg: 80}
  ideal_stretch:
    caption: Fully stretched, arms overhead, hips, knees and ankles straight, toes pointed.
    trunk_deg: 0
    head_deg: 0
    near: {shoulder_deg: 180, elbow_deg: 180, hip_deg: 180, knee_deg: 180, ankle_deg: 150}
  ideal_hurdle:
    caption: The hurdle, one thigh lifted level, the other leg straight with the toes pointed, arms overhead.
    trunk_deg: 0
    head_deg: 0
    near: {shoulder_deg: 175, elbow_deg: 180, hip_deg: 90, knee_deg: 90, ankle_deg: 140}
    far: {shoulder_deg: 175, elbow_deg: 180, hip_deg: 180, knee_deg: 180, ankle_deg: 150}
  ideal_layout:
    caption: Layout, the body straight from head to pointed toes.
    trunk_deg: 0
    head_deg: 0
    near: {shoulder_deg: 90, elbow_deg: 180, hip_deg: 180, knee_deg: 180, ankle_deg: 150}
  ideal_pike:
    caption: Pike, bent at the hips only, legs straight and together, toes pointed.
    trunk_deg: 50
    head_deg: 5
    near: {shoulder_deg: 70, elbow_deg: 175, hip_deg: 45, knee_deg: 180, ankle_deg: 150}
  ideal_open_pike:
    caption: Open pike, hips bent, arms out to the sides (seen end-on from the side).
    trunk_deg: 45
    head_deg: 5
    near: {shoulder_deg: 95, elbow_deg: 180, hip_deg: 70, knee_deg: 180, ankle_deg: 150}
  ideal_closed_pike:
    caption: Closed pike, chest on the legs, hands holding behind the knees.
    trunk_deg: 60
    head_deg: 10
    near: {shoulder_deg: 40, elbow_deg: 150, hip_deg: 30, knee_deg: 180, ankle_deg: 150}
  ideal_semi_closed_pike:
    caption: Semi-closed pike, hips bent, hands touching the lower legs.
    trunk_deg: 55
    head_deg: 5
    near: {shoulder_deg: 65, elbow_deg: 170, hip_deg: 40, knee_deg: 180, ankle_deg: 150}
  ideal_reach:
    caption: The reach before take-off, stretched on the toes, arms above the head, leaning slightly forward.
    ground: board
    trunk_deg: 5
    head_deg: 0
    near: {shoulder_deg: 170, elbow_deg: 180, hip_deg: 180, knee_deg: 180, ankle_deg: 130}
  ideal_tuck:
    caption: Tuck, knees to the chest, heels to the seat, hands on the shins, toes pointed.
    trunk_deg: 30
    head_deg: 10
    near: {shoulder_deg: 45, elbow_deg: 100, hip_deg: 40, knee_deg: 35, ankle_deg: 150}
