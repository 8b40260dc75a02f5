-- dyn_trials.sql - the trials the dynamics stage considers: every trial whose kinematics are
-- stored with status 'ok' (?1 = one trial id, or 0 for all), with what the moments depend on
-- beyond the kinematics: the pitcher (for the body mass), the session's throw direction, the
-- trial's kind; column 17, once the marker map, is NULL (the dynamics apply none).  ?2/?3 =
-- N/K of `--shard K/N` (?2 = 0: every shard; see kin_trials.sql).
SELECT k.trial_id, k.frames, k.rate_hz, coalesce(k.events_status, ''), k.cycle_registration, k.mirrored,
       k.input_hash, k.L1_m, k.L2_m, k.L3_m, k.L4_m, k.L5_m, k.L6_m, k.L7_m, k.L8_m,
       t.kind, coalesce(s.throw_direction, '+X'), NULL, s.pitcher_id, p.code, k.deriv_method
FROM trial_kinematics k
JOIN trial t ON t.id = k.trial_id
LEFT JOIN session s ON s.id = t.session_id
LEFT JOIN pitcher p ON p.id = s.pitcher_id
WHERE k.status = 'ok' AND (?1 = 0 OR k.trial_id = ?1)
  AND (coalesce(?2, 0) = 0 OR pitchlab_shard(coalesce(p.code, t.path), ?2) = ?3)
ORDER BY k.trial_id;
