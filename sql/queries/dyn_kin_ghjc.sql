-- dyn_kin_ghjc.sql - the GHJC the kinematics stored for trial ?1: its trial mean in the trunk
-- frame (m) and its path in the lab (frames x 3 float64, mirrored for a left-hander).
SELECT ghjc_trunk_x_m, ghjc_trunk_y_m, ghjc_trunk_z_m, ghjc FROM trial_kinematics WHERE trial_id = ?1;
