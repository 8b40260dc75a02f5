-- link_manifest_path.sql - link_manifest.sql for the one trial at absolute path ?1 (not
-- NULL): the same rows, each statement reaching its manifest row and its trial through the
-- path's unique index.  The import runs it inside each trial's transaction; the form with
-- "?1 IS NULL OR m.path = ?1" can use no index, so there every trial scanned the whole
-- manifest three times and the import's cost per trial grew with the manifest.

INSERT OR IGNORE INTO pitcher (code)
SELECT m.pitcher_code FROM trial_manifest m
WHERE m.path = ?1 AND m.pitcher_code IS NOT NULL;

INSERT OR IGNORE INTO session (pitcher_id, date)
SELECT p.id, coalesce(m.session_date, 'undated')
FROM trial_manifest m JOIN pitcher p ON p.code = m.pitcher_code
WHERE m.path = ?1;

UPDATE trial SET
    session_id = (SELECT s.id FROM trial_manifest m
                  JOIN pitcher p ON p.code = m.pitcher_code
                  JOIN session s ON s.pitcher_id = p.id AND s.date = coalesce(m.session_date, 'undated')
                  WHERE m.path = trial.path),
    pitch_type = coalesce((SELECT m.pitch_type FROM trial_manifest m WHERE m.path = trial.path), pitch_type),
    pitch_number = coalesce((SELECT m.pitch_number FROM trial_manifest m WHERE m.path = trial.path), pitch_number),
    ball_speed_mps = coalesce((SELECT m.ball_speed_mps FROM trial_manifest m WHERE m.path = trial.path), ball_speed_mps),
    kind = coalesce((SELECT m.kind FROM trial_manifest m WHERE m.path = trial.path), kind)
WHERE trial.path = ?1 AND EXISTS (SELECT 1 FROM trial_manifest m WHERE m.path = ?1);
