# pitchlab compute and export (issue 4) on the demo cohort.  The demo's left-handed pitcher
# (P003) carries right-arm marker names, so after the left-handed mirror his throwing-arm
# markers are missing: his four trials are the per-trial failures, the rest compute.
$ pitchlab compute --bogus
? 2
! --bogus
$ pitchlab compute --trial abc
? 2
! --trial takes a trial id
$ pitchlab compute --jobs 0
? 2
! --jobs takes a number
$ pitchlab compute
? 0
> kinematics: 0 trials: 0 computed (0 without a pitch cycle), 0 unchanged, 0 failed
$ pitchlab compute --trial 7
? 1
! no trial 7
$ pitchlab help compute
? 0
> usage: pitchlab compute [--trial ID] [--force] [--jobs N] [--db PATH]
$ pitchlab demo --dir $T/d
? 0
$ pitchlab compute --db $T/d/pitchlab.db
? 1
> kinematics: 12 trials: 8 computed (0 without a pitch cycle), 0 unchanged, 4 failed
! P003_CB_01.c3d): missing marker(s) RSAA, RSAC, RSPC, RELB, REMP, RWRA, RWRB, RFIN
! 4 of 12 trials could not be computed
$ pitchlab compute --db $T/d/pitchlab.db
? 0
> kinematics: 12 trials: 0 computed (0 without a pitch cycle), 12 unchanged, 0 failed
$ pitchlab compute --db $T/d/pitchlab.db --trial 2 --force
? 0
> kinematics: 1 trials: 1 computed (0 without a pitch cycle), 0 unchanged, 0 failed
$ pitchlab param set filter_cutoff_hz 12 --db $T/d/pitchlab.db
? 0
$ pitchlab compute --db $T/d/pitchlab.db --jobs 1
? 1
> kinematics: 12 trials: 8 computed (0 without a pitch cycle), 0 unchanged, 4 failed
$ pitchlab export --db $T/d/pitchlab.db --trial 1 --csv
? 0
> frame,time_s,trunk_x_m,trunk_y_m,trunk_z_m,trunk_tilt_deg,trunk_tilt_vel_dps,trunk_lean_deg,trunk_lean_vel_dps,trunk_rotation_deg,trunk_rotation_vel_dps,gh_abduction_deg,gh_abduction_vel_dps,gh_horizontal_abduction_deg,gh_horizontal_abduction_vel_dps,gh_rotation_deg,gh_rotation_vel_dps,elbow_flexion_deg,elbow_flexion_vel_dps,wrist_flexion_deg,wrist_flexion_vel_dps,wrist_ulnar_deviation_deg,wrist_ulnar_deviation_vel_dps,wrist_pronation_deg,wrist_pronation_vel_dps
> 249,0.996,
$ pitchlab export --db $T/d/pitchlab.db --trial 9 --csv
? 1
! trial 9: kinematics could not be computed: missing marker(s)
$ pitchlab export --db $T/d/pitchlab.db --trial 999 --csv
? 1
! trial 999 has no kinematics
$ pitchlab export --db $T/d/pitchlab.db --trial 1
? 2
! give --csv
$ pitchlab export --db $T/d/pitchlab.db --csv
? 2
! export needs --trial ID
$ pitchlab export --db $T/d/pitchlab.db --trial x1 --csv
? 2
! --trial takes a trial id
$ pitchlab help export
? 0
> usage: pitchlab export --trial ID --csv [--db PATH]
