-- 018_storage.sql - derived series on a grid below their own error, the Newton-Euler series
-- stored relative to the Lagrangian ones, and indexes for the foreign keys that had none.
--
-- Applied once by db.c when PRAGMA user_version < 18.
--
-- Precision of what is stored from now on (src/base/blob.h gives the byte layout; every
-- BLOB written before keeps reading as it was written: float64, float32 or the float32 codec
-- of 015_storage.sql):
--   marker.samples, marker.camera_mask, analog_channel.samples, segment_pose.samples
--                              bit for bit as imported (015_storage.sql), unchanged.
--   Derived per-frame series: trial_kinematics.q, qd, qdd, omega, ghjc; trial_dynamics.net,
--   drive, muscle_q, muscle_length, muscle_velocity, muscle_force, loads, power; and the
--   cycle curves cycle_series.data, cycle_moment_series.data, cycle_load_series.data:
--                              each column of a BLOB (one coordinate, moment, load component
--                              ...) is rounded to a multiple of 2^e, the power of two between
--                              2^-17 and 2^-16 of the column's largest magnitude M in that
--                              BLOB: a rounding of at most 2^-17 M = 7.6e-6 M (e.g. 0.76 mN m
--                              on a 100 N m moment, 2.3e-5 rad on 3 rad).  Their own error is
--                              far larger: marker noise of ~0.5 mm through the low-pass filter
--                              and the derivatives leaves errors of the order of 1e-3 of a
--                              column's scale in the angles and more in the moments, which the
--                              grid's rounding, 100 times smaller, hardly adds to.
--                              float32 (015) kept 24 bits of each value; the grid keeps 17 of
--                              the column's scale, and the rest was noise that no lossless
--                              coder removes (the derived series now take 0.44 of their
--                              float32 size, 0.34 with the relative rows below).  Checks that need more are made in memory on the double
--                              values before storing: the Lagrange/Newton-Euler agreement
--                              (trial_dynamics.check_max_rel_diff, 1e-9), never from these.
--   Scalar REAL columns (events, peaks, energies, summaries) stay float64 as computed.
--   A database older than 015 that migrates now packs its cycle rows with pitchlab_pack,
--   which writes this grid too (015's comment says float32: what it wrote at the time).
--
-- Newton-Euler rows relative to the Lagrangian rows.  The two models' series of one trial
-- agree to ~1e-9 and differ otherwise only by the ball before release (and the muscles are
-- the same), so a trial_dynamics row with model = 'newton' (and its cycle_moment_series and
-- cycle_load_series rows) stores each series as its integer difference from the 'lagrange'
-- row's on the same grid, when that row exists and its grid is at least as fine (blob.h
-- blob_encode_ref; else it stands alone).  The difference carries a hash of the Lagrangian
-- BLOB; reading it needs that BLOB: pitchlab_series(newton.data, i, lagrange.data) (the
-- views below do it), and a relative BLOB read without its reference is NULL, not a wrong
-- number.  Before a Lagrangian row is deleted or its series changed, the triggers below
-- rewrite the Newton-Euler row's series to stand alone (pitchlab_resolve), so no row ever
-- depends on one that is gone.  The functions are pitchlab's (src/base/blob_sql.h): other
-- SQLite clients load them with the extension build/rel/pitchlab_sqlite.so (README "Ad-hoc
-- queries"); without it these views and deletes of dynamics rows stop with "no such
-- function", they never read or leave wrong values.

CREATE TRIGGER trial_dynamics_keep_newton_delete BEFORE DELETE ON trial_dynamics WHEN OLD.model = 'lagrange'
BEGIN
  UPDATE trial_dynamics SET
    net = pitchlab_resolve(net, OLD.net),
    drive = pitchlab_resolve(drive, OLD.drive),
    muscle_q = pitchlab_resolve(muscle_q, OLD.muscle_q),
    muscle_length = pitchlab_resolve(muscle_length, OLD.muscle_length),
    muscle_velocity = pitchlab_resolve(muscle_velocity, OLD.muscle_velocity),
    muscle_force = pitchlab_resolve(muscle_force, OLD.muscle_force),
    loads = pitchlab_resolve(loads, OLD.loads),
    power = pitchlab_resolve(power, OLD.power)
  WHERE trial_id = OLD.trial_id AND model = 'newton';
END;
CREATE TRIGGER trial_dynamics_keep_newton_update BEFORE UPDATE OF net, drive, muscle_q, muscle_length, muscle_velocity, muscle_force, loads, power ON trial_dynamics
WHEN OLD.model = 'lagrange'
BEGIN
  UPDATE trial_dynamics SET
    net = pitchlab_resolve(net, OLD.net),
    drive = pitchlab_resolve(drive, OLD.drive),
    muscle_q = pitchlab_resolve(muscle_q, OLD.muscle_q),
    muscle_length = pitchlab_resolve(muscle_length, OLD.muscle_length),
    muscle_velocity = pitchlab_resolve(muscle_velocity, OLD.muscle_velocity),
    muscle_force = pitchlab_resolve(muscle_force, OLD.muscle_force),
    loads = pitchlab_resolve(loads, OLD.loads),
    power = pitchlab_resolve(power, OLD.power)
  WHERE trial_id = OLD.trial_id AND model = 'newton';
END;
CREATE TRIGGER cycle_moment_series_keep_newton_delete BEFORE DELETE ON cycle_moment_series WHEN OLD.model = 'lagrange'
BEGIN
  UPDATE cycle_moment_series SET data = pitchlab_resolve(data, OLD.data) WHERE trial_id = OLD.trial_id AND model = 'newton';
END;
CREATE TRIGGER cycle_moment_series_keep_newton_update BEFORE UPDATE OF data ON cycle_moment_series WHEN OLD.model = 'lagrange'
BEGIN
  UPDATE cycle_moment_series SET data = pitchlab_resolve(data, OLD.data) WHERE trial_id = OLD.trial_id AND model = 'newton';
END;
CREATE TRIGGER cycle_load_series_keep_newton_delete BEFORE DELETE ON cycle_load_series WHEN OLD.model = 'lagrange'
BEGIN
  UPDATE cycle_load_series SET data = pitchlab_resolve(data, OLD.data) WHERE trial_id = OLD.trial_id AND model = 'newton';
END;
CREATE TRIGGER cycle_load_series_keep_newton_update BEFORE UPDATE OF data ON cycle_load_series WHEN OLD.model = 'lagrange'
BEGIN
  UPDATE cycle_load_series SET data = pitchlab_resolve(data, OLD.data) WHERE trial_id = OLD.trial_id AND model = 'newton';
END;

-- cycle, cycle_moment and cycle_load as in 015_storage.sql (the same columns and rows), each
-- Newton-Euler series read with its Lagrangian reference.  CROSS JOIN keeps the series the
-- outer loop: with a plain join SQLite's planner may take cycle_point outside (it did for the
-- report's per-point averages over one model), and then every row is another trial's series,
-- decoded again (30 s per figure on 6,516 trials instead of under a second).
DROP VIEW cycle;
CREATE VIEW cycle AS
SELECT s.trial_id, p.point, 100.0 * p.point / (s.points - 1) AS pct,
       pitchlab_series(s.data, p.point * 20 + 0) AS trunk_tilt,
       pitchlab_series(s.data, p.point * 20 + 1) AS trunk_lean,
       pitchlab_series(s.data, p.point * 20 + 2) AS trunk_rotation,
       pitchlab_series(s.data, p.point * 20 + 3) AS gh_abduction,
       pitchlab_series(s.data, p.point * 20 + 4) AS gh_horizontal_abduction,
       pitchlab_series(s.data, p.point * 20 + 5) AS gh_rotation,
       pitchlab_series(s.data, p.point * 20 + 6) AS elbow_flexion,
       pitchlab_series(s.data, p.point * 20 + 7) AS wrist_flexion,
       pitchlab_series(s.data, p.point * 20 + 8) AS wrist_ulnar_deviation,
       pitchlab_series(s.data, p.point * 20 + 9) AS wrist_pronation,
       pitchlab_series(s.data, p.point * 20 + 10) AS trunk_tilt_vel,
       pitchlab_series(s.data, p.point * 20 + 11) AS trunk_lean_vel,
       pitchlab_series(s.data, p.point * 20 + 12) AS trunk_rotation_vel,
       pitchlab_series(s.data, p.point * 20 + 13) AS gh_abduction_vel,
       pitchlab_series(s.data, p.point * 20 + 14) AS gh_horizontal_abduction_vel,
       pitchlab_series(s.data, p.point * 20 + 15) AS gh_rotation_vel,
       pitchlab_series(s.data, p.point * 20 + 16) AS elbow_flexion_vel,
       pitchlab_series(s.data, p.point * 20 + 17) AS wrist_flexion_vel,
       pitchlab_series(s.data, p.point * 20 + 18) AS wrist_ulnar_deviation_vel,
       pitchlab_series(s.data, p.point * 20 + 19) AS wrist_pronation_vel
FROM cycle_series s CROSS JOIN cycle_point p ON p.point < s.points;

DROP VIEW cycle_moment;
CREATE VIEW cycle_moment AS
SELECT s.trial_id, s.model, p.point, 100.0 * p.point / (s.points - 1) AS pct,
       pitchlab_series(s.data, p.point * 28 + 0, r.data) AS gh_abduction_net_nm,
       pitchlab_series(s.data, p.point * 28 + 1, r.data) AS gh_abduction_drive_nm,
       pitchlab_series(s.data, p.point * 28 + 2, r.data) AS gh_abduction_biceps_nm,
       pitchlab_series(s.data, p.point * 28 + 3, r.data) AS gh_abduction_triceps_nm,
       pitchlab_series(s.data, p.point * 28 + 4, r.data) AS gh_abduction_deltoid_nm,
       pitchlab_series(s.data, p.point * 28 + 5, r.data) AS gh_abduction_pectoralis_major_nm,
       pitchlab_series(s.data, p.point * 28 + 6, r.data) AS gh_abduction_infraspinatus_nm,
       pitchlab_series(s.data, p.point * 28 + 7, r.data) AS gh_horizontal_abduction_net_nm,
       pitchlab_series(s.data, p.point * 28 + 8, r.data) AS gh_horizontal_abduction_drive_nm,
       pitchlab_series(s.data, p.point * 28 + 9, r.data) AS gh_horizontal_abduction_biceps_nm,
       pitchlab_series(s.data, p.point * 28 + 10, r.data) AS gh_horizontal_abduction_triceps_nm,
       pitchlab_series(s.data, p.point * 28 + 11, r.data) AS gh_horizontal_abduction_deltoid_nm,
       pitchlab_series(s.data, p.point * 28 + 12, r.data) AS gh_horizontal_abduction_pectoralis_major_nm,
       pitchlab_series(s.data, p.point * 28 + 13, r.data) AS gh_horizontal_abduction_infraspinatus_nm,
       pitchlab_series(s.data, p.point * 28 + 14, r.data) AS gh_rotation_net_nm,
       pitchlab_series(s.data, p.point * 28 + 15, r.data) AS gh_rotation_drive_nm,
       pitchlab_series(s.data, p.point * 28 + 16, r.data) AS gh_rotation_biceps_nm,
       pitchlab_series(s.data, p.point * 28 + 17, r.data) AS gh_rotation_triceps_nm,
       pitchlab_series(s.data, p.point * 28 + 18, r.data) AS gh_rotation_deltoid_nm,
       pitchlab_series(s.data, p.point * 28 + 19, r.data) AS gh_rotation_pectoralis_major_nm,
       pitchlab_series(s.data, p.point * 28 + 20, r.data) AS gh_rotation_infraspinatus_nm,
       pitchlab_series(s.data, p.point * 28 + 21, r.data) AS elbow_flexion_net_nm,
       pitchlab_series(s.data, p.point * 28 + 22, r.data) AS elbow_flexion_drive_nm,
       pitchlab_series(s.data, p.point * 28 + 23, r.data) AS elbow_flexion_biceps_nm,
       pitchlab_series(s.data, p.point * 28 + 24, r.data) AS elbow_flexion_triceps_nm,
       pitchlab_series(s.data, p.point * 28 + 25, r.data) AS elbow_flexion_deltoid_nm,
       pitchlab_series(s.data, p.point * 28 + 26, r.data) AS elbow_flexion_pectoralis_major_nm,
       pitchlab_series(s.data, p.point * 28 + 27, r.data) AS elbow_flexion_infraspinatus_nm
FROM cycle_moment_series s CROSS JOIN cycle_point p ON p.point < s.points
LEFT JOIN cycle_moment_series r ON r.trial_id = s.trial_id AND r.model = 'lagrange' AND s.model = 'newton';

DROP VIEW cycle_load;
CREATE VIEW cycle_load AS
SELECT s.trial_id, s.model, p.point, 100.0 * p.point / (s.points - 1) AS pct,
       pitchlab_series(s.data, p.point * 36 + 0, r.data) AS shoulder_force_x_n,
       pitchlab_series(s.data, p.point * 36 + 1, r.data) AS shoulder_force_y_n,
       pitchlab_series(s.data, p.point * 36 + 2, r.data) AS shoulder_force_z_n,
       pitchlab_series(s.data, p.point * 36 + 3, r.data) AS shoulder_moment_x_nm,
       pitchlab_series(s.data, p.point * 36 + 4, r.data) AS shoulder_moment_y_nm,
       pitchlab_series(s.data, p.point * 36 + 5, r.data) AS shoulder_moment_z_nm,
       pitchlab_series(s.data, p.point * 36 + 6, r.data) AS shoulder_prox_force_x_n,
       pitchlab_series(s.data, p.point * 36 + 7, r.data) AS shoulder_prox_force_y_n,
       pitchlab_series(s.data, p.point * 36 + 8, r.data) AS shoulder_prox_force_z_n,
       pitchlab_series(s.data, p.point * 36 + 9, r.data) AS shoulder_prox_moment_x_nm,
       pitchlab_series(s.data, p.point * 36 + 10, r.data) AS shoulder_prox_moment_y_nm,
       pitchlab_series(s.data, p.point * 36 + 11, r.data) AS shoulder_prox_moment_z_nm,
       pitchlab_series(s.data, p.point * 36 + 12, r.data) AS elbow_force_x_n,
       pitchlab_series(s.data, p.point * 36 + 13, r.data) AS elbow_force_y_n,
       pitchlab_series(s.data, p.point * 36 + 14, r.data) AS elbow_force_z_n,
       pitchlab_series(s.data, p.point * 36 + 15, r.data) AS elbow_moment_x_nm,
       pitchlab_series(s.data, p.point * 36 + 16, r.data) AS elbow_moment_y_nm,
       pitchlab_series(s.data, p.point * 36 + 17, r.data) AS elbow_moment_z_nm,
       pitchlab_series(s.data, p.point * 36 + 18, r.data) AS elbow_prox_force_x_n,
       pitchlab_series(s.data, p.point * 36 + 19, r.data) AS elbow_prox_force_y_n,
       pitchlab_series(s.data, p.point * 36 + 20, r.data) AS elbow_prox_force_z_n,
       pitchlab_series(s.data, p.point * 36 + 21, r.data) AS elbow_prox_moment_x_nm,
       pitchlab_series(s.data, p.point * 36 + 22, r.data) AS elbow_prox_moment_y_nm,
       pitchlab_series(s.data, p.point * 36 + 23, r.data) AS elbow_prox_moment_z_nm,
       pitchlab_series(s.data, p.point * 36 + 24, r.data) AS wrist_force_x_n,
       pitchlab_series(s.data, p.point * 36 + 25, r.data) AS wrist_force_y_n,
       pitchlab_series(s.data, p.point * 36 + 26, r.data) AS wrist_force_z_n,
       pitchlab_series(s.data, p.point * 36 + 27, r.data) AS wrist_moment_x_nm,
       pitchlab_series(s.data, p.point * 36 + 28, r.data) AS wrist_moment_y_nm,
       pitchlab_series(s.data, p.point * 36 + 29, r.data) AS wrist_moment_z_nm,
       pitchlab_series(s.data, p.point * 36 + 30, r.data) AS wrist_prox_force_x_n,
       pitchlab_series(s.data, p.point * 36 + 31, r.data) AS wrist_prox_force_y_n,
       pitchlab_series(s.data, p.point * 36 + 32, r.data) AS wrist_prox_force_z_n,
       pitchlab_series(s.data, p.point * 36 + 33, r.data) AS wrist_prox_moment_x_nm,
       pitchlab_series(s.data, p.point * 36 + 34, r.data) AS wrist_prox_moment_y_nm,
       pitchlab_series(s.data, p.point * 36 + 35, r.data) AS wrist_prox_moment_z_nm
FROM cycle_load_series s CROSS JOIN cycle_point p ON p.point < s.points
LEFT JOIN cycle_load_series r ON r.trial_id = s.trial_id AND r.model = 'lagrange' AND s.model = 'newton';

-- Foreign keys without an index: deleting or re-importing a trial scanned these tables once
-- per trial (SQLite looks up the referencing rows of every deleted parent row).
CREATE INDEX trial_kinematics_ghjc_trial ON trial_kinematics(ghjc_trial_id);
CREATE INDEX muscle_param_set_trial ON muscle_param_set(trial_id);
CREATE INDEX emg_result_mvc_trial ON emg_result(mvc_trial_id);
CREATE INDEX whatif_scenario_trial ON whatif_scenario(trial_id);
CREATE INDEX session_marker_map ON session(marker_map_id);
