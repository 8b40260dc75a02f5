-- dyn_export.sql - the stored dynamics of trial ?1 under model ?2 for `pitchlab export`.
SELECT status, reason, frames, net, drive, muscle_q, muscle_length, muscle_velocity, muscle_force
FROM trial_dynamics WHERE trial_id = ?1 AND model = ?2;
