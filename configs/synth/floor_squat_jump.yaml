# A dry-land squat jump: the diver holds a squat (knees and hips bent, arms
# back) on a rigid floor, then drives up with no dip first, the arms swinging
# through to overhead, and lands on the toes, taking the landing in the knees
# and hips. Landmarks only (no scene): `divelab synth --config THIS --out DIR`
# writes landmarks.csv and truth.json (its take-off, landing, flight time and
# rise); `divelab analyze DIR/landmarks.csv --config THIS` analyses it.
dive:
  surface: floor               # springboard | floor
athlete:
  body_mass_kg: 62
  height_m: 1.68
motion:
  takeoff: standing            # a jump from the floor starts standing
  jump: squat                  # countermovement | squat
  stand_s: 0.8                 # s held still in the squat before the push
  landing_s: 0.6               # s recorded after the toes touch down
camera:
  sample_rate_hz: 100
noise:
  landmark_sd_m: 0.002
  seed: 4
