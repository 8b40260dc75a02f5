-- kin_cal_matrix.sql - the entries of a calibration matrix (JSON text ?1), row-major.
SELECT j.key, j.value FROM json_each(?1) j ORDER BY j.key;
