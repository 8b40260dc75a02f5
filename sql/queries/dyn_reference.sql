-- dyn_reference.sql - the stored Lagrangian series of trial ?1 that its Newton-Euler series
-- are written relative to (src/base/blob.h blob_encode_ref: the two models' moments agree to
-- ~1e-9 and differ otherwise only by the ball, so the Newton-Euler row costs little more than
-- its differences).  Columns in the order of dyn_insert.sql's BLOBs, then the cycle curves.
SELECT d.net, d.drive, d.muscle_q, d.muscle_length, d.muscle_velocity, d.muscle_force, d.loads, d.power,
       (SELECT c.data FROM cycle_moment_series c WHERE c.trial_id = d.trial_id AND c.model = 'lagrange'),
       (SELECT c.data FROM cycle_load_series c WHERE c.trial_id = d.trial_id AND c.model = 'lagrange')
FROM trial_dynamics d WHERE d.trial_id = ?1 AND d.model = 'lagrange' AND d.status = 'ok';
