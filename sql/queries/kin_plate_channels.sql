-- kin_plate_channels.sql - the force platforms of trial ?1, one row per (plate, channel):
-- plate index, type, position of the channel in the plate's list, 1-based analog channel
-- number, and the plate's calibration matrix (JSON, may be NULL).
SELECT p.idx, p.type, j.key, j.value, p.cal_matrix
FROM force_platform p, json_each(p.channels) j
WHERE p.trial_id = ?1
ORDER BY p.idx, j.key;
