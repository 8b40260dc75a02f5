-- demo_summary.sql - one line per imported trial for `pitchlab demo`: pitcher, hand, mass,
-- pitch type and number, ball speed (mph), frames, and the counts of markers, analog
-- channels and events stored for it.
SELECT p.code, p.throws, a.mass_kg, t.pitch_type, t.pitch_number, t.ball_speed_mps / 0.44704,
       t.frames,
       (SELECT count(*) FROM marker m WHERE m.trial_id = t.id),
       (SELECT count(*) FROM analog_channel c WHERE c.trial_id = t.id),
       (SELECT count(*) FROM event e WHERE e.trial_id = t.id)
FROM trial t
JOIN session s ON s.id = t.session_id
JOIN pitcher p ON p.id = s.pitcher_id
LEFT JOIN anthropometrics a ON a.pitcher_id = p.id
ORDER BY p.code, t.pitch_type, t.pitch_number;
