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

-- fastball_pitch: pitch_summary (sql/kinematics.sql: one row per pitch with the pitcher, the
-- pitch and its trial_summary columns) restricted to four-seam fastballs (pitch_type 'FF').
DROP VIEW IF EXISTS fastball_pitch;
CREATE VIEW fastball_pitch AS SELECT * FROM pitch_summary WHERE pitch_type = 'FF';

-- ff_vs_cb_pitch: pitch_summary restricted to fastballs and curveballs ('FF', 'CB'), the
-- comparison of the dissertation's Tables 21-22 (fit pitch_type against it, or use
-- `pitchlab compare --view ff_vs_cb_pitch --by pitch_type --group pitcher`).
DROP VIEW IF EXISTS ff_vs_cb_pitch;
CREATE VIEW ff_vs_cb_pitch AS SELECT * FROM pitch_summary WHERE pitch_type IN ('FF', 'CB');

-- The same subsets of pitch_dataset (sql/study_views.sql: kinematics and moment peaks).
DROP VIEW IF EXISTS fastball_dataset;
CREATE VIEW fastball_dataset AS SELECT * FROM pitch_dataset WHERE pitch_type = 'FF';
DROP VIEW IF EXISTS ff_vs_cb_dataset;
CREATE VIEW ff_vs_cb_dataset AS SELECT * FROM pitch_dataset WHERE pitch_type IN ('FF', 'CB');
