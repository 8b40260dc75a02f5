-- kin_ghjc_candidates.sql - the trials of session ?1 a functional GHJC may be fitted on, the
-- preferred first: range-of-motion, then model, then static trials, oldest first; with the
-- content hash (part of every session trial's input hash), frames and point rate.
SELECT id, content_hash, frames, point_rate FROM trial
WHERE session_id = ?1 AND kind IN ('rom', 'model', 'static')
ORDER BY CASE kind WHEN 'rom' THEN 0 WHEN 'model' THEN 1 ELSE 2 END, id;
