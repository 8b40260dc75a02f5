-- 022_cycle_points.sql - cycle, cycle_moment and cycle_load read each stored series once.
-- The same columns and rows as in 018_storage.sql, each value the same pitchlab_series()
-- result, now through the table-valued pitchlab_points(data, columns, points [, ref])
-- (src/base/blob_sql.c): one decode and one copy of the series per trial (and model)
-- instead of a call with the series' bytes per point and column, which SQLite copied and
-- pitchlab_series compared against its cache every time (half of the report's time and of
-- pitch_dataset's on the full demo cohort).  A Newton-Euler series is read with its
-- Lagrangian reference as before; rows come per series in point order, as from cycle_point.

DROP VIEW cycle;
CREATE VIEW cycle AS
SELECT s.trial_id, p.point, 100.0 * p.point / (s.points - 1) AS pct,
       p.v0 AS trunk_tilt,
       p.v1 AS trunk_lean,
       p.v2 AS trunk_rotation,
       p.v3 AS gh_abduction,
       p.v4 AS gh_horizontal_abduction,
       p.v5 AS gh_rotation,
       p.v6 AS elbow_flexion,
       p.v7 AS wrist_flexion,
       p.v8 AS wrist_ulnar_deviation,
       p.v9 AS wrist_pronation,
       p.v10 AS trunk_tilt_vel,
       p.v11 AS trunk_lean_vel,
       p.v12 AS trunk_rotation_vel,
       p.v13 AS gh_abduction_vel,
       p.v14 AS gh_horizontal_abduction_vel,
       p.v15 AS gh_rotation_vel,
       p.v16 AS elbow_flexion_vel,
       p.v17 AS wrist_flexion_vel,
       p.v18 AS wrist_ulnar_deviation_vel,
       p.v19 AS wrist_pronation_vel
FROM cycle_series s CROSS JOIN pitchlab_points(s.data, 20, s.points) p;

DROP VIEW cycle_moment;
CREATE VIEW cycle_moment AS
SELECT s.trial_id, s.model, p.point, 100.0 * p.point / (s.points - 1) AS pct,
       p.v0 AS gh_abduction_net_nm,
       p.v1 AS gh_abduction_drive_nm,
       p.v2 AS gh_abduction_biceps_nm,
       p.v3 AS gh_abduction_triceps_nm,
       p.v4 AS gh_abduction_deltoid_nm,
       p.v5 AS gh_abduction_pectoralis_major_nm,
       p.v6 AS gh_abduction_infraspinatus_nm,
       p.v7 AS gh_horizontal_abduction_net_nm,
       p.v8 AS gh_horizontal_abduction_drive_nm,
       p.v9 AS gh_horizontal_abduction_biceps_nm,
       p.v10 AS gh_horizontal_abduction_triceps_nm,
       p.v11 AS gh_horizontal_abduction_deltoid_nm,
       p.v12 AS gh_horizontal_abduction_pectoralis_major_nm,
       p.v13 AS gh_horizontal_abduction_infraspinatus_nm,
       p.v14 AS gh_rotation_net_nm,
       p.v15 AS gh_rotation_drive_nm,
       p.v16 AS gh_rotation_biceps_nm,
       p.v17 AS gh_rotation_triceps_nm,
       p.v18 AS gh_rotation_deltoid_nm,
       p.v19 AS gh_rotation_pectoralis_major_nm,
       p.v20 AS gh_rotation_infraspinatus_nm,
       p.v21 AS elbow_flexion_net_nm,
       p.v22 AS elbow_flexion_drive_nm,
       p.v23 AS elbow_flexion_biceps_nm,
       p.v24 AS elbow_flexion_triceps_nm,
       p.v25 AS elbow_flexion_deltoid_nm,
       p.v26 AS elbow_flexion_pectoralis_major_nm,
       p.v27 AS elbow_flexion_infraspinatus_nm
FROM cycle_moment_series s
LEFT JOIN cycle_moment_series r ON r.trial_id = s.trial_id AND r.model = 'lagrange' AND s.model = 'newton'
CROSS JOIN pitchlab_points(s.data, 28, s.points, r.data) p;

DROP VIEW cycle_load;
CREATE VIEW cycle_load AS
SELECT s.trial_id, s.model, p.point, 100.0 * p.point / (s.points - 1) AS pct,
       p.v0 AS shoulder_force_x_n,
       p.v1 AS shoulder_force_y_n,
       p.v2 AS shoulder_force_z_n,
       p.v3 AS shoulder_moment_x_nm,
       p.v4 AS shoulder_moment_y_nm,
       p.v5 AS shoulder_moment_z_nm,
       p.v6 AS shoulder_prox_force_x_n,
       p.v7 AS shoulder_prox_force_y_n,
       p.v8 AS shoulder_prox_force_z_n,
       p.v9 AS shoulder_prox_moment_x_nm,
       p.v10 AS shoulder_prox_moment_y_nm,
       p.v11 AS shoulder_prox_moment_z_nm,
       p.v12 AS elbow_force_x_n,
       p.v13 AS elbow_force_y_n,
       p.v14 AS elbow_force_z_n,
       p.v15 AS elbow_moment_x_nm,
       p.v16 AS elbow_moment_y_nm,
       p.v17 AS elbow_moment_z_nm,
       p.v18 AS elbow_prox_force_x_n,
       p.v19 AS elbow_prox_force_y_n,
       p.v20 AS elbow_prox_force_z_n,
       p.v21 AS elbow_prox_moment_x_nm,
       p.v22 AS elbow_prox_moment_y_nm,
       p.v23 AS elbow_prox_moment_z_nm,
       p.v24 AS wrist_force_x_n,
       p.v25 AS wrist_force_y_n,
       p.v26 AS wrist_force_z_n,
       p.v27 AS wrist_moment_x_nm,
       p.v28 AS wrist_moment_y_nm,
       p.v29 AS wrist_moment_z_nm,
       p.v30 AS wrist_prox_force_x_n,
       p.v31 AS wrist_prox_force_y_n,
       p.v32 AS wrist_prox_force_z_n,
       p.v33 AS wrist_prox_moment_x_nm,
       p.v34 AS wrist_prox_moment_y_nm,
       p.v35 AS wrist_prox_moment_z_nm
FROM cycle_load_series s
LEFT JOIN cycle_load_series r ON r.trial_id = s.trial_id AND r.model = 'lagrange' AND s.model = 'newton'
CROSS JOIN pitchlab_points(s.data, 36, s.points, r.data) p;
