-- kin_analog.sql - analog channel ?2 (0-based idx) of trial ?1: its samples BLOB.
SELECT n_samples, samples FROM analog_channel WHERE trial_id = ?1 AND idx = ?2;
