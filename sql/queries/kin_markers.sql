-- kin_markers.sql - the markers of trial ?1 (label, import-time model name, samples BLOB).
SELECT label, model_name, samples FROM marker WHERE trial_id = ?1 AND point_kind = 'marker' ORDER BY idx;
