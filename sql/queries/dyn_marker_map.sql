-- dyn_marker_map.sql - the entries of marker map ?1 (lab label -> model name).
SELECT label, model_name FROM marker_map_entry WHERE marker_map_id = ?1 ORDER BY id;
