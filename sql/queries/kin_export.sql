-- kin_export.sql - what `pitchlab export` reads of trial ?1.
SELECT status, reason, frames, rate_hz, q, qd FROM trial_kinematics WHERE trial_id = ?1;
