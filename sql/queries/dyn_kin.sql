-- dyn_kin.sql - the full-rate kinematics of trial ?1 (q, qd, qdd: frames x 13 float64;
-- valid: frames bytes).
SELECT q, qd, qdd, valid FROM trial_kinematics WHERE trial_id = ?1;
