-- dyn_kin.sql - what the dynamics read of trial ?1's kinematics (003_kinematics.sql,
-- 016_kin_landmarks.sql): q, qd, qdd (frames x 13, float32 as stored), valid (frames bytes);
-- the trial-mean GHJC, RSAC, CLAV and RSAA in the trunk frame (m, float64) and where those
-- came from (landmark_note, or why there are none); the GHJC path in the lab (frames x 3,
-- float32, mirrored for a left-hander), which only the ghjc_path option uses.
SELECT q, qd, qdd, valid,
       ghjc_trunk_x_m, ghjc_trunk_y_m, ghjc_trunk_z_m,
       rsac_trunk_x_m, rsac_trunk_y_m, rsac_trunk_z_m,
       clav_trunk_x_m, clav_trunk_y_m, clav_trunk_z_m,
       rsaa_trunk_x_m, rsaa_trunk_y_m, rsaa_trunk_z_m,
       landmark_note, ghjc
FROM trial_kinematics WHERE trial_id = ?1;
