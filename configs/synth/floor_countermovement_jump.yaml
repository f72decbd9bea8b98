# A dry-land countermovement jump: the diver stands on a rigid floor, dips
# with the arms swinging down and back, drives up with the arms swinging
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
  jump: countermovement        # countermovement | squat
  stand_s: 0.5                 # s standing still before the dip
  landing_s: 0.6               # s recorded after the toes touch down
camera:
  sample_rate_hz: 100
noise:
  landmark_sd_m: 0.002
  seed: 3
