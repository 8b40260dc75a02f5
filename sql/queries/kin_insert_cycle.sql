-- kin_insert_cycle.sql - one cycle row: trial, point, pct, the ten angles, the ten velocities.
INSERT INTO cycle (trial_id, point, pct,
    trunk_tilt, trunk_lean, trunk_rotation, gh_abduction, gh_horizontal_abduction, gh_rotation,
    elbow_flexion, wrist_flexion, wrist_ulnar_deviation, wrist_pronation,
    trunk_tilt_vel, trunk_lean_vel, trunk_rotation_vel, gh_abduction_vel, gh_horizontal_abduction_vel,
    gh_rotation_vel, elbow_flexion_vel, wrist_flexion_vel, wrist_ulnar_deviation_vel, wrist_pronation_vel)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22, ?23);
