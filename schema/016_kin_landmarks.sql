-- 016_kin_landmarks.sql - the kinematics store what the dynamics need, so the dynamics read
-- no marker (src/kin/trial.h): the trial-mean landmarks in the trunk frame that place the
-- muscle origins of MODEL.md 5 (RSAC for the deltoid, CLAV for the pectoralis major, RSAA
-- for the infraspinatus), beside the trial-mean GHJC (ghjc_trunk_*, 003_kinematics.sql) and
-- the GHJC path (ghjc) already there.
--
-- Applied once by db.c when PRAGMA user_version < 16.
--
-- New columns of trial_kinematics (NULL for a failed trial, and for rows stored before this
-- migration: the kinematics stage recomputes those, see kin_stored.sql):
--   rsac_trunk_x_m, _y_m, _z_m   trial-mean RSAC in the trunk frame T (m), averaged over the
--   clav_trunk_x_m, _y_m, _z_m   frames whose kinematics are valid and whose unfiltered trunk
--   rsaa_trunk_x_m, _y_m, _z_m   (C7 T10 CLAV STRN), shoulder (RSAC, RSAA when present) and
--                                elbow (RELB REMP) markers are all present, each marker taken
--                                into T built from the same unfiltered markers (the landmarks
--                                the dissertation writes with a bar over the marker's name).
--                                REAL: float64 as computed, so the dynamics use exactly the
--                                value the kinematics found.
--       A trial without RSAA (Plug-in-Gait and Driveline OpenBiomechanics marker sets carry
--       no shoulder cluster) has RSAA at the pose_rsaa_*_m offset from the trial-mean GHJC,
--       the estimate markerless trials use (013_poses.sql); a markerless trial has RSAC, CLAV
--       and RSAA at their pose_*_m offsets.  Only the infraspinatus' origin depends on RSAA.
--   landmark_note   where the landmarks came from ('markers', 'markers; no RSAA: ...',
--                   'segment poses: ...'), or, with the coordinates NULL, why no frame gave
--                   them (the dynamics of that trial then fail with this text).
-- The GHJC path stays in the lab frame (ghjc, float32 as 015_storage.sql states): the
-- dynamics take it into T with the stored trunk angles and derive its rates with kin/deriv
-- by the kinematics' own deriv_method, only under the ghjc_path option (off by default), so
-- no rate series is stored for an option most studies leave off.
-- trial_dynamics.ghjc_source (005_dynamics.sql) is now 'kinematics' or 'path': the
-- 'reconstructed' GHJC (from the markers, for kinematics without ghjc_trunk_*) is gone with
-- the dynamics' reading of markers; such kinematics are recomputed first.

ALTER TABLE trial_kinematics ADD COLUMN rsac_trunk_x_m REAL;
ALTER TABLE trial_kinematics ADD COLUMN rsac_trunk_y_m REAL;
ALTER TABLE trial_kinematics ADD COLUMN rsac_trunk_z_m REAL;
ALTER TABLE trial_kinematics ADD COLUMN clav_trunk_x_m REAL;
ALTER TABLE trial_kinematics ADD COLUMN clav_trunk_y_m REAL;
ALTER TABLE trial_kinematics ADD COLUMN clav_trunk_z_m REAL;
ALTER TABLE trial_kinematics ADD COLUMN rsaa_trunk_x_m REAL;
ALTER TABLE trial_kinematics ADD COLUMN rsaa_trunk_y_m REAL;
ALTER TABLE trial_kinematics ADD COLUMN rsaa_trunk_z_m REAL;
ALTER TABLE trial_kinematics ADD COLUMN landmark_note TEXT;

-- The pose_rsaa_* offsets now also place RSAA for marker trials without it.
UPDATE model_param
SET source = 'pitchlab estimate (the anterior acromion relative to the GHJC; used by markerless trials and by marker sets without RSAA, e.g. Plug-in-Gait / OBP)',
    description = 'RSAA - GHJC along the trunk ' ||
                  CASE name WHEN 'pose_rsaa_x_m' THEN 'x (anterior)' WHEN 'pose_rsaa_y_m' THEN 'y (left)' ELSE 'z (superior)' END ||
                  ': markerless trials and marker trials without RSAA (the infraspinatus origin, MODEL.md 5)'
WHERE name IN ('pose_rsaa_x_m', 'pose_rsaa_y_m', 'pose_rsaa_z_m');
