-- kin_insert_event.sql - one trial_event row: trial, event, frame, time, pct, method, estimated,
-- then the ten angles and the ten velocities at the event's frame (003_kinematics.sql).
INSERT INTO trial_event (trial_id, event, frame, time_s, pct, method, estimated,
    trunk_tilt, trunk_lean, trunk_rotation, gh_abduction, gh_horizontal_abduction, gh_rotation,
    elbow_flexion, wrist_flexion, wrist_ulnar_deviation, wrist_pronation,
    trunk_tilt_vel, trunk_lean_vel, trunk_rotation_vel, gh_abduction_vel, gh_horizontal_abduction_vel,
    gh_rotation_vel, elbow_flexion_vel, wrist_flexion_vel, wrist_ulnar_deviation_vel, wrist_pronation_vel)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22,
    ?23, ?24, ?25, ?26, ?27);
