-- kin_insert_kinematics.sql - one trial_kinematics row (003_kinematics.sql and 016_kin_landmarks.sql
-- document each column).
INSERT INTO trial_kinematics (trial_id, status, reason, events_status, events_reason, frames, rate_hz, mirrored,
    ghjc_method, ghjc_trial_id, ghjc_note, ghjc_rms_m, ghjc_rcond,
    gaps_filled, frames_filled, gaps_left, frames_left, frames_invalid,
    filter_cutoff_hz, filter_order, max_gap, deriv_method, cycle_registration,
    L1_m, L2_m, L3_m, L4_m, L5_m, L6_m, L7_m, L8_m, q, qd, qdd, omega, valid,
    peak_ir_velocity_rps, peak_elbow_extension_velocity_rps,
    input_hash, param_hash, pitchlab_version, computed_at, ghjc, ghjc_trunk_x_m, ghjc_trunk_y_m, ghjc_trunk_z_m,
    rsac_trunk_x_m, rsac_trunk_y_m, rsac_trunk_z_m, clav_trunk_x_m, clav_trunk_y_m, clav_trunk_z_m,
    rsaa_trunk_x_m, rsaa_trunk_y_m, rsaa_trunk_z_m, landmark_note)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22, ?23,
    ?24, ?25, ?26, ?27, ?28, ?29, ?30, ?31, ?32, ?33, ?34, ?35, ?36, ?37, ?38, ?39, ?40, ?41, ?42,
    ?43, ?44, ?45, ?46, ?47, ?48, ?49, ?50, ?51, ?52, ?53, ?54, ?55, ?56);
