-- link_manifest.sql - give trials their pitcher, session and pitch columns from
-- trial_manifest (rows of trials.csv or a file-name pattern).
--
-- ?1 is the absolute path of one trial, or NULL for every manifest row.  Run by the import
-- stage inside its transaction: after a trial is stored, and after a trials CSV is read.
-- A manifest row without a pitcher leaves the trial unassigned; one without a session date
-- puts it in the pitcher's 'undated' session.

INSERT OR IGNORE INTO pitcher (code)
SELECT DISTINCT m.pitcher_code FROM trial_manifest m
WHERE m.pitcher_code IS NOT NULL AND (?1 IS NULL OR m.path = ?1);

INSERT OR IGNORE INTO session (pitcher_id, date)
SELECT DISTINCT p.id, coalesce(m.session_date, 'undated')
FROM trial_manifest m JOIN pitcher p ON p.code = m.pitcher_code
WHERE (?1 IS NULL OR m.path = ?1);

UPDATE trial SET
    session_id = (SELECT s.id FROM trial_manifest m
                  JOIN pitcher p ON p.code = m.pitcher_code
                  JOIN session s ON s.pitcher_id = p.id AND s.date = coalesce(m.session_date, 'undated')
                  WHERE m.path = trial.path),
    pitch_type = coalesce((SELECT m.pitch_type FROM trial_manifest m WHERE m.path = trial.path), pitch_type),
    pitch_number = coalesce((SELECT m.pitch_number FROM trial_manifest m WHERE m.path = trial.path), pitch_number),
    ball_speed_mps = coalesce((SELECT m.ball_speed_mps FROM trial_manifest m WHERE m.path = trial.path), ball_speed_mps),
    kind = coalesce((SELECT m.kind FROM trial_manifest m WHERE m.path = trial.path), kind)
WHERE trial.path IN (SELECT m.path FROM trial_manifest m WHERE ?1 IS NULL OR m.path = ?1);
