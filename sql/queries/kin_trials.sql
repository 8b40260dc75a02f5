-- kin_trials.sql - the trials `pitchlab compute` considers, with what their kinematics depend
-- on beyond their own markers: the pitcher's hand, the session's throw direction and marker
-- map, and the stored input_hash (NULL when never computed, or stored before
-- 016_kin_landmarks.sql without the landmarks); then the pitcher's latest
-- measured mass and height (OBP's foot-plant events and trial_lower_body need them).  ?1 = one
-- trial id, or NULL for every trial; ?2/?3 = N/K of `--shard K/N` (?2 = 0: every shard),
-- partitioned by pitcher code (the trial's path when it has no pitcher) as import --shard
-- partitions files (src/base/shard.h).  Sessions first, so the GHJC fit of a session is computed once.
SELECT t.id, t.path, t.content_hash, t.frames, t.point_rate, t.analog_rate, t.kind, t.session_id,
       coalesce(p.throws, 'R'), coalesce(s.throw_direction, '+X'), s.marker_map_id,
       CASE WHEN k.status = 'ok' AND k.landmark_note IS NULL THEN NULL ELSE k.input_hash END,
       (SELECT a.mass_kg FROM anthropometrics a WHERE a.pitcher_id = s.pitcher_id AND a.mass_kg IS NOT NULL
        ORDER BY a.measured_on IS NULL, a.measured_on DESC, a.id DESC LIMIT 1),
       (SELECT a.height_m FROM anthropometrics a WHERE a.pitcher_id = s.pitcher_id AND a.height_m IS NOT NULL
        ORDER BY a.measured_on IS NULL, a.measured_on DESC, a.id DESC LIMIT 1)
FROM trial t
LEFT JOIN session s ON s.id = t.session_id
LEFT JOIN pitcher p ON p.id = s.pitcher_id
LEFT JOIN trial_kinematics k ON k.trial_id = t.id
WHERE (?1 IS NULL OR t.id = ?1)
  AND (coalesce(?2, 0) = 0 OR pitchlab_shard(coalesce(p.code, t.path), ?2) = ?3)
ORDER BY t.session_id, t.id;
