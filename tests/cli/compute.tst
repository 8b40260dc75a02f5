# pitchlab compute and export (kinematics) on a small synthetic cohort (pitchlab synth: two
# pitchers, one left-handed, two fastballs and one range-of-motion trial each).
$ pitchlab compute --bogus
? 2
! --bogus
$ pitchlab compute --trial abc
? 2
! --trial takes a trial id
$ pitchlab compute --jobs 0
? 2
! --jobs takes a number
$ pitchlab compute extra
? 2
! compute takes no arguments
$ pitchlab compute
? 0
> kinematics: 0 trials: 0 computed (0 without a pitch cycle), 0 unchanged, 0 failed
$ pitchlab compute --trial 7
? 1
! no trial 7
$ pitchlab help compute
? 0
> usage: pitchlab compute [--trial ID] [--force] [--jobs N] [--model lagrange|newton|both|none] [--db PATH]
$ pitchlab synth --out $T/s --pitchers 2 --pitch-types FF --pitches 2 --seed 5
? 0
$ pitchlab import subjects $T/s/subjects.csv
? 0
$ pitchlab import trials $T/s/trials.csv
? 0
$ pitchlab import c3d $T/s
? 0
> 6 files: 6 imported
$ pitchlab compute
? 0
> kinematics: 6 trials: 6 computed (0 without a pitch cycle), 0 unchanged, 0 failed
$ pitchlab compute
? 0
> kinematics: 6 trials: 0 computed (0 without a pitch cycle), 6 unchanged, 0 failed
$ pitchlab compute --trial 2 --force
? 0
> kinematics: 1 trials: 1 computed (0 without a pitch cycle), 0 unchanged, 0 failed
$ pitchlab param set filter_cutoff_hz 12
? 0
$ pitchlab compute --jobs 1
? 0
> kinematics: 6 trials: 6 computed (0 without a pitch cycle), 0 unchanged, 0 failed
$ pitchlab export --trial 1 --csv
? 0
> trial_id,pitcher,pitch_type,throws,frame,time_s,pct_cycle,event,fc_frame,mer_frame,br_frame,mir_frame,
> trunk_x_m,trunk_y_m,trunk_z_m,trunk_tilt_deg,trunk_tilt_vel_dps,trunk_lean_deg,trunk_lean_vel_dps,trunk_rotation_deg,trunk_rotation_vel_dps,gh_abduction_deg,gh_abduction_vel_dps,gh_horizontal_abduction_deg,gh_horizontal_abduction_vel_dps,gh_rotation_deg,gh_rotation_vel_dps,elbow_flexion_deg,elbow_flexion_vel_dps,wrist_flexion_deg,wrist_flexion_vel_dps,wrist_ulnar_deviation_deg,wrist_ulnar_deviation_vel_dps,wrist_pronation_deg,wrist_pronation_vel_dps
> 1,P001,FF,L,0,0,
$ pitchlab export --trial 999 --csv
? 1
! no trial 999
$ pitchlab export --trial 1
? 2
! give --csv
$ pitchlab export --csv
? 2
! export needs --trial ID
$ pitchlab export --trial x1 --csv
? 2
! --trial takes a trial id
$ pitchlab export --trial 1 --csv extra
? 2
! export takes no arguments
$ pitchlab help export
? 0
> usage: pitchlab export (--trial ID | --trials ID,ID,... | --view V) --csv [--cycle] [--all-columns]
> pitchlab export --trial ID --format csv|trc|mot|sto [--model M] [--out FILE] [--db PATH]
# moments (MODEL.md 5): both models, the export's moment columns, model errors
# the lagrange moments were computed with the kinematics above (the default model)
$ pitchlab compute --model both
? 0
> dynamics: 12 trial-model pairs: 6 computed (2 without a pitch cycle), 6 unchanged, 0 failed
$ pitchlab compute --model both
? 0
> dynamics: 12 trial-model pairs: 0 computed (0 without a pitch cycle), 12 unchanged, 0 failed
$ pitchlab compute --model sideways
? 2
! --model takes lagrange, newton, both or none
$ pitchlab export --trial 1 --csv --model newton
? 0
> gh_rotation_net_nm
> infraspinatus_force_n
> shoulder_force_z_n
> elbow_prox_moment_x_nm
> wrist_prox_moment_z_nm
> elbow_varus_moment_nm
> shoulder_internal_rotation_moment_nm
$ sh -c 'pitchlab export --trial 1 --csv | head -1 | tr , "\n" | wc -l'
? 0
> 128
$ sh -c 'pitchlab export --trial 1 --csv --all-columns | head -1 | tr , "\n" | wc -l'
? 0
> 167
# interchange: several trials, views, the cycle, OpenSim files, events back into the C3D
$ sh -c 'pitchlab export --trials 1,2 --csv | cut -d, -f1 | sort -u | tr "\n" " "'
? 0
> 1 2 trial_id
$ sh -c 'pitchlab export --trials 1,2 --csv | grep -c ",MER,"'
? 0
> 2
$ pitchlab export --trials 1,x --csv
? 2
! --trials takes a trial id
$ sh -c 'pitchlab export --view pitch_trial --csv --cycle | wc -l'
? 0
> 405
$ sh -c 'pitchlab export --view pitch_trial --csv --cycle | head -1'
? 0
> trial_id,pitcher,pitch_type,throws,point,pct,mer_pct,br_pct,
$ sh -c 'pitchlab export --trial 1 --csv --cycle --model newton | head -1 | tr , "\n"'
? 0
> gh_rotation_net_nm
> shoulder_force_z_n
> elbow_prox_moment_x_nm
> wrist_prox_moment_z_nm
> elbow_varus_moment_nm
> shoulder_internal_rotation_moment_nm
$ pitchlab export --view no_such_view --csv
? 1
! no view or table no_such_view
$ pitchlab export --trials 1,3 --csv --cycle --out c.csv
? 1
! trial 3 left out
$ sh -c 'cut -d, -f1 c.csv | sort -u | tr "\n" " "'
? 0
> 1 trial_id
$ pitchlab export --trial 1 --format sto --model newton
? 0
> Inverse Dynamics Generalized Forces
> inDegrees=no
> endheader
> time	trunk_tx_force	trunk_ty_force	trunk_tz_force	trunk_tilt_moment	trunk_lean_moment	trunk_rotation_moment	gh_abduction_moment
$ pitchlab export --trial 1 --format mot
? 0
> Coordinates
> inDegrees=yes
> time	trunk_tx	trunk_ty	trunk_tz	trunk_tilt	trunk_lean	trunk_rotation	gh_abduction	gh_horizontal_abduction	gh_rotation	elbow_flexion
$ pitchlab export --trial 4 --format trc --out t4.trc
? 0
$ sh -c 'head -3 t4.trc'
? 0
> PathFileType	4	(X/Y/Z)	t4.trc
> DataRate	CameraRate	NumFrames	NumMarkers	Units	OrigDataRate	OrigDataStartFrame	OrigNumFrames
$ pitchlab export --trials 1,2 --format trc
? 2
! writes one trial
$ pitchlab export --trial 1 --format mot --model newton
? 2
! --model goes with --format csv or sto
$ pitchlab export --trial 1 --format xls
? 2
! --format takes csv, trc, mot or sto
$ pitchlab --db $T/trc.db import trc $T/t4.trc
? 0
> 1 files: 1 imported
$ pitchlab --db $T/trc.db import trc $T/t4.trc
? 0
> 1 unchanged
$ pitchlab --db $T/trc.db compute --model none
? 0
> 1 computed
$ sh -c 'printf "PathFileType\t4\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n100\t100\t1\t1\tmm\nFrame#\tTime\tA\n\t\tX1\tY1\tZ1\n\n1\t0\t1\tx\t3\n" > bad.trc; pitchlab --db trc.db import trc bad.trc'
? 1
! bad.trc: line 7, column 4: Y of marker A is not a number
$ pitchlab c3d write-events --trial 4 --out $T/ev.c3d
? 0
> 4 pitch events written
$ pitchlab c3d dump $T/ev.c3d --json
? 0
> "values":["Foot Strike","MER","Ball Release","MIR"]
$ pitchlab c3d write-events --trial 4
? 2
! write-events takes --trial ID --out FILE.c3d
$ pitchlab c3d write-events --trial 99 --out $T/x.c3d
? 1
! no trial 99
# the OBP metrics: one row per pitch, the Newtonian loads of both pitchers (one left-handed,
# computed in the right-arm view, so its varus moment is positive too)
$ sh -c 'printf "SELECT count(*), count(elbow_varus_moment), sum(elbow_varus_moment > 0), count(DISTINCT p_throws), count(arm_slot) FROM poi;\n" > poi.sql; pitchlab sql poi.sql'
? 0
> 4,4,4,2,4
# the lower body's lead knee, centre of gravity and counter-rotation (poi_lower_body): every pitch
# of the synthetic cohort carries the markers they need; its centre of gravity moves toward the
# plate at 2-4.5 m/s and the knee extends at release
$ sh -c 'printf "SELECT count(*), count(lead_knee_extension_angular_velo_br), sum(max_cog_velo_x BETWEEN 2 AND 4.5), count(cog_velo_pkh), count(torso_rotation_min), sum(lead_knee_extension_angular_velo_br > 0) FROM poi_lower_body;\n" > low.sql; pitchlab sql low.sql'
? 0
> 4,4,4,4,4,4
$ pitchlab export --trial 1 --csv --model sideways
? 2
! unknown model
