-- dyn_export.sql - the stored dynamics of trial ?1 under model ?2 for `pitchlab export`
-- (loads: the joint loads of schema/007_loads.sql, NULL for dynamics stored before them),
-- then the Lagrangian row's same series, which a Newton-Euler row's are stored relative to
-- (schema/018_storage.sql; NULL for the Lagrangian row itself).
SELECT d.status, d.reason, d.frames, d.net, d.drive, d.muscle_q, d.muscle_length, d.muscle_velocity, d.muscle_force,
       d.loads, r.net, r.drive, r.muscle_q, r.muscle_length, r.muscle_velocity, r.muscle_force, r.loads
FROM trial_dynamics d
LEFT JOIN trial_dynamics r ON r.trial_id = d.trial_id AND r.model = 'lagrange' AND d.model = 'newton'
WHERE d.trial_id = ?1 AND d.model = ?2;
