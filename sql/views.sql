-- views.sql - the analysis views every study starts from.  Re-created by db.c whenever
-- this file changes, so each begins with DROP VIEW IF EXISTS.
--
-- pitch_trial: one row per pitching trial with who threw it and how: trial_id, pitcher
--   (code), throws (R/L), level, age, height_m, mass_kg (the latest anthropometrics of the
--   pitcher), session_date, pitch_type, pitch_number, ball_speed_mps, ball_speed_mph,
--   point_rate, frames.  Trials not yet linked to a pitcher (no trials.csv row) are left out.
DROP VIEW IF EXISTS pitch_trial;
CREATE VIEW pitch_trial AS
SELECT t.id AS trial_id, p.code AS pitcher, p.throws, p.level, p.age,
       a.height_m, a.mass_kg, s.date AS session_date, t.pitch_type, t.pitch_number,
       t.ball_speed_mps, t.ball_speed_mps / 0.44704 AS ball_speed_mph, t.point_rate, t.frames
FROM trial t
JOIN session s ON s.id = t.session_id
JOIN pitcher p ON p.id = s.pitcher_id
LEFT JOIN anthropometrics a ON a.id = (SELECT a2.id FROM anthropometrics a2 WHERE a2.pitcher_id = p.id
                                        ORDER BY a2.measured_on DESC, a2.id DESC LIMIT 1)
WHERE t.kind = 'pitch';

-- fastball_trial: pitch_trial restricted to four-seam fastballs (pitch_type 'FF').
DROP VIEW IF EXISTS fastball_trial;
CREATE VIEW fastball_trial AS SELECT * FROM pitch_trial WHERE pitch_type = 'FF';

-- ff_vs_cb_trial: pitch_trial restricted to fastballs and curveballs ('FF', 'CB'), the
-- comparison of the dissertation's Tables 21-22.
DROP VIEW IF EXISTS ff_vs_cb_trial;
CREATE VIEW ff_vs_cb_trial AS SELECT * FROM pitch_trial WHERE pitch_type IN ('FF', 'CB');
