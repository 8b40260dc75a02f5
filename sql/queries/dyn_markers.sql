-- dyn_markers.sql - the markers of trial ?1 (label, import-time model name, samples BLOB of
-- frames x 4 float32), from which the stage takes the trial-mean landmarks.
SELECT label, model_name, samples FROM marker WHERE trial_id = ?1 AND point_kind = 'marker' ORDER BY idx;
