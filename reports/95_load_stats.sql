-- report_curve_load_stats: per pitch type and cycle point, count, mean and mean square of the
-- joint loads of MODEL.md 4b in the distal segment's frame, over the 'newton' rows of
-- `cycle_load` (the Newton-Euler model, ball while held), in one pass; the load figures turn
-- them into mean and SD.  report_cycle_load_n: series (pitch type), pitchers, pitches with a
-- pitch cycle of loads (the n of the captions).
-- The cycle rows are decoded once into a MATERIALIZED table first: grouped straight from the
-- view, SQLite sorts the stored series' BLOBs by point and decodes one per row (30 s per
-- figure on 6,516 trials; measured 4.4 s against 0.7 s on 1,008).  That table keeps only the
-- columns the statistics use: each column is a pitchlab_series call per point and trial.
-- report_curve_load_stats is read by three figures (96, 97, 98): `-- once:` makes the report
-- evaluate it once (reports/report.h).
-- once: report_curve_load_stats
DROP VIEW IF EXISTS report_curve_load_stats;
CREATE VIEW report_curve_load_stats AS
WITH cyc_rows AS MATERIALIZED (SELECT trial_id, model, point, pct, shoulder_force_x_n, shoulder_force_y_n,
    shoulder_force_z_n, shoulder_moment_x_nm, shoulder_moment_y_nm, shoulder_moment_z_nm, elbow_force_x_n,
    elbow_force_y_n, elbow_force_z_n, elbow_moment_x_nm, elbow_moment_y_nm, elbow_moment_z_nm,
    wrist_force_x_n, wrist_force_y_n, wrist_force_z_n, wrist_moment_x_nm, wrist_moment_y_nm,
    wrist_moment_z_nm FROM cycle_load WHERE model = 'newton')
SELECT p.pitch_type, c.point, avg(c.pct) AS pct,
       count(c.shoulder_force_x_n) AS n_shoulder_force_x_n, avg(c.shoulder_force_x_n) AS m_shoulder_force_x_n, avg(c.shoulder_force_x_n * c.shoulder_force_x_n) AS s_shoulder_force_x_n,
       count(c.shoulder_force_y_n) AS n_shoulder_force_y_n, avg(c.shoulder_force_y_n) AS m_shoulder_force_y_n, avg(c.shoulder_force_y_n * c.shoulder_force_y_n) AS s_shoulder_force_y_n,
       count(c.shoulder_force_z_n) AS n_shoulder_force_z_n, avg(c.shoulder_force_z_n) AS m_shoulder_force_z_n, avg(c.shoulder_force_z_n * c.shoulder_force_z_n) AS s_shoulder_force_z_n,
       count(c.shoulder_moment_x_nm) AS n_shoulder_moment_x_nm, avg(c.shoulder_moment_x_nm) AS m_shoulder_moment_x_nm, avg(c.shoulder_moment_x_nm * c.shoulder_moment_x_nm) AS s_shoulder_moment_x_nm,
       count(c.shoulder_moment_y_nm) AS n_shoulder_moment_y_nm, avg(c.shoulder_moment_y_nm) AS m_shoulder_moment_y_nm, avg(c.shoulder_moment_y_nm * c.shoulder_moment_y_nm) AS s_shoulder_moment_y_nm,
       count(c.shoulder_moment_z_nm) AS n_shoulder_moment_z_nm, avg(c.shoulder_moment_z_nm) AS m_shoulder_moment_z_nm, avg(c.shoulder_moment_z_nm * c.shoulder_moment_z_nm) AS s_shoulder_moment_z_nm,
       count(c.elbow_force_x_n) AS n_elbow_force_x_n, avg(c.elbow_force_x_n) AS m_elbow_force_x_n, avg(c.elbow_force_x_n * c.elbow_force_x_n) AS s_elbow_force_x_n,
       count(c.elbow_force_y_n) AS n_elbow_force_y_n, avg(c.elbow_force_y_n) AS m_elbow_force_y_n, avg(c.elbow_force_y_n * c.elbow_force_y_n) AS s_elbow_force_y_n,
       count(c.elbow_force_z_n) AS n_elbow_force_z_n, avg(c.elbow_force_z_n) AS m_elbow_force_z_n, avg(c.elbow_force_z_n * c.elbow_force_z_n) AS s_elbow_force_z_n,
       count(c.elbow_moment_x_nm) AS n_elbow_moment_x_nm, avg(c.elbow_moment_x_nm) AS m_elbow_moment_x_nm, avg(c.elbow_moment_x_nm * c.elbow_moment_x_nm) AS s_elbow_moment_x_nm,
       count(c.elbow_moment_y_nm) AS n_elbow_moment_y_nm, avg(c.elbow_moment_y_nm) AS m_elbow_moment_y_nm, avg(c.elbow_moment_y_nm * c.elbow_moment_y_nm) AS s_elbow_moment_y_nm,
       count(c.elbow_moment_z_nm) AS n_elbow_moment_z_nm, avg(c.elbow_moment_z_nm) AS m_elbow_moment_z_nm, avg(c.elbow_moment_z_nm * c.elbow_moment_z_nm) AS s_elbow_moment_z_nm,
       count(c.wrist_force_x_n) AS n_wrist_force_x_n, avg(c.wrist_force_x_n) AS m_wrist_force_x_n, avg(c.wrist_force_x_n * c.wrist_force_x_n) AS s_wrist_force_x_n,
       count(c.wrist_force_y_n) AS n_wrist_force_y_n, avg(c.wrist_force_y_n) AS m_wrist_force_y_n, avg(c.wrist_force_y_n * c.wrist_force_y_n) AS s_wrist_force_y_n,
       count(c.wrist_force_z_n) AS n_wrist_force_z_n, avg(c.wrist_force_z_n) AS m_wrist_force_z_n, avg(c.wrist_force_z_n * c.wrist_force_z_n) AS s_wrist_force_z_n,
       count(c.wrist_moment_x_nm) AS n_wrist_moment_x_nm, avg(c.wrist_moment_x_nm) AS m_wrist_moment_x_nm, avg(c.wrist_moment_x_nm * c.wrist_moment_x_nm) AS s_wrist_moment_x_nm,
       count(c.wrist_moment_y_nm) AS n_wrist_moment_y_nm, avg(c.wrist_moment_y_nm) AS m_wrist_moment_y_nm, avg(c.wrist_moment_y_nm * c.wrist_moment_y_nm) AS s_wrist_moment_y_nm,
       count(c.wrist_moment_z_nm) AS n_wrist_moment_z_nm, avg(c.wrist_moment_z_nm) AS m_wrist_moment_z_nm, avg(c.wrist_moment_z_nm * c.wrist_moment_z_nm) AS s_wrist_moment_z_nm
FROM cyc_rows c JOIN trial p ON p.id = c.trial_id AND p.kind = 'pitch' AND p.session_id IS NOT NULL
WHERE c.model = 'newton' AND p.pitch_type IS NOT NULL
GROUP BY p.pitch_type, c.point;

DROP VIEW IF EXISTS report_cycle_load_n;
CREATE VIEW report_cycle_load_n AS
SELECT t.pitch_type AS series, count(DISTINCT se.pitcher_id) AS pitchers, count(*) AS pitches
FROM trial t JOIN session se ON se.id = t.session_id
WHERE t.kind = 'pitch' AND t.pitch_type IS NOT NULL
  AND EXISTS (SELECT 1 FROM cycle_load c WHERE c.trial_id = t.id AND c.model = 'newton')
GROUP BY t.pitch_type;
