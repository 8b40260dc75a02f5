-- kin_plates.sql - the force platforms of trial ?1, for the lead-foot plate's vertical force
-- and the ground reaction forces in the lab: index, type, channels (JSON array of 1-based
-- analog channel numbers), corners (JSON 4 x 3, metres, lab) and calibration matrix (JSON,
-- row-major, may be NULL).
SELECT idx, type, channels, corners, cal_matrix FROM force_platform WHERE trial_id = ?1 ORDER BY idx;
