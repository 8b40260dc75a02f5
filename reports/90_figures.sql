-- 90_figures.sql - what the figure files (reports/9N_fig_*.sql) share: the per-point statistics
-- of the pitch-cycle tables, the event marks and the numbers of pitchers and pitches behind
-- the curves.  A helper file: no `-- title:` or `-- figure:`, so no table or figure of its own.
--
-- report_curve_angle_stats, report_curve_moment_stats: per pitch type and cycle point, count,
-- mean and mean square of every column, in one pass over `cycle` (angles, rad) and over the
-- 'lagrange' rows of `cycle_moment` (N m); each figure turns them into mean and SD.
-- report_curve_mark: series (pitch type), label ('MER', 'BR'), pct: where each type's events
-- fall on average, drawn as ticks on the x axis.
-- report_cycle_n, report_cycle_moment_n: series (pitch type), pitchers, pitches with a pitch
-- cycle of angles, of Lagrangian moments (the n of the captions).
-- The cycle rows are decoded once into a MATERIALIZED table first: grouped straight from the
-- view, SQLite sorts the stored series' BLOBs by point and decodes one per row (30 s per
-- figure on 6,516 trials; measured 4.4 s against 0.7 s on 1,008).  That table keeps only the
-- columns the statistics use: each column is a pitchlab_series call per point and trial.
-- report_curve_moment_stats is read by three figures (92, 93, 94): `-- once:` makes the report
-- evaluate it once (reports/report.h).
-- once: report_curve_moment_stats
DROP VIEW IF EXISTS report_curve_angle_stats;
CREATE VIEW report_curve_angle_stats AS
WITH cyc_rows AS MATERIALIZED (SELECT trial_id, point, pct, trunk_tilt, trunk_lean, trunk_rotation,
    gh_abduction, gh_horizontal_abduction, gh_rotation, elbow_flexion FROM cycle)
SELECT p.pitch_type, c.point, avg(c.pct) AS pct,
       count(c.trunk_tilt) AS n_trunk_tilt, avg(c.trunk_tilt) AS m_trunk_tilt, avg(c.trunk_tilt * c.trunk_tilt) AS s_trunk_tilt,
       count(c.trunk_lean) AS n_trunk_lean, avg(c.trunk_lean) AS m_trunk_lean, avg(c.trunk_lean * c.trunk_lean) AS s_trunk_lean,
       count(c.trunk_rotation) AS n_trunk_rotation, avg(c.trunk_rotation) AS m_trunk_rotation, avg(c.trunk_rotation * c.trunk_rotation) AS s_trunk_rotation,
       count(c.gh_abduction) AS n_gh_abduction, avg(c.gh_abduction) AS m_gh_abduction, avg(c.gh_abduction * c.gh_abduction) AS s_gh_abduction,
       count(c.gh_horizontal_abduction) AS n_gh_horizontal_abduction, avg(c.gh_horizontal_abduction) AS m_gh_horizontal_abduction, avg(c.gh_horizontal_abduction * c.gh_horizontal_abduction) AS s_gh_horizontal_abduction,
       count(c.gh_rotation) AS n_gh_rotation, avg(c.gh_rotation) AS m_gh_rotation, avg(c.gh_rotation * c.gh_rotation) AS s_gh_rotation,
       count(c.elbow_flexion) AS n_elbow_flexion, avg(c.elbow_flexion) AS m_elbow_flexion, avg(c.elbow_flexion * c.elbow_flexion) AS s_elbow_flexion
FROM cyc_rows c JOIN trial p ON p.id = c.trial_id AND p.kind = 'pitch' AND p.session_id IS NOT NULL WHERE p.pitch_type IS NOT NULL
GROUP BY p.pitch_type, c.point;

DROP VIEW IF EXISTS report_curve_moment_stats;
CREATE VIEW report_curve_moment_stats AS
WITH cyc_rows AS MATERIALIZED (SELECT trial_id, model, point, pct, gh_abduction_net_nm,
    gh_abduction_drive_nm, gh_abduction_deltoid_nm, gh_horizontal_abduction_net_nm,
    gh_horizontal_abduction_drive_nm, gh_horizontal_abduction_pectoralis_major_nm, gh_rotation_net_nm,
    gh_rotation_drive_nm, gh_rotation_infraspinatus_nm, elbow_flexion_net_nm, elbow_flexion_drive_nm,
    elbow_flexion_biceps_nm, elbow_flexion_triceps_nm FROM cycle_moment WHERE model = 'lagrange')
SELECT p.pitch_type, c.point, avg(c.pct) AS pct,
       count(c.gh_abduction_net_nm) AS n_gh_abduction_net_nm, avg(c.gh_abduction_net_nm) AS m_gh_abduction_net_nm, avg(c.gh_abduction_net_nm * c.gh_abduction_net_nm) AS s_gh_abduction_net_nm,
       count(c.gh_horizontal_abduction_net_nm) AS n_gh_horizontal_abduction_net_nm, avg(c.gh_horizontal_abduction_net_nm) AS m_gh_horizontal_abduction_net_nm, avg(c.gh_horizontal_abduction_net_nm * c.gh_horizontal_abduction_net_nm) AS s_gh_horizontal_abduction_net_nm,
       count(c.gh_rotation_net_nm) AS n_gh_rotation_net_nm, avg(c.gh_rotation_net_nm) AS m_gh_rotation_net_nm, avg(c.gh_rotation_net_nm * c.gh_rotation_net_nm) AS s_gh_rotation_net_nm,
       count(c.elbow_flexion_net_nm) AS n_elbow_flexion_net_nm, avg(c.elbow_flexion_net_nm) AS m_elbow_flexion_net_nm, avg(c.elbow_flexion_net_nm * c.elbow_flexion_net_nm) AS s_elbow_flexion_net_nm,
       count(c.gh_abduction_drive_nm) AS n_gh_abduction_drive_nm, avg(c.gh_abduction_drive_nm) AS m_gh_abduction_drive_nm, avg(c.gh_abduction_drive_nm * c.gh_abduction_drive_nm) AS s_gh_abduction_drive_nm,
       count(c.gh_horizontal_abduction_drive_nm) AS n_gh_horizontal_abduction_drive_nm, avg(c.gh_horizontal_abduction_drive_nm) AS m_gh_horizontal_abduction_drive_nm, avg(c.gh_horizontal_abduction_drive_nm * c.gh_horizontal_abduction_drive_nm) AS s_gh_horizontal_abduction_drive_nm,
       count(c.gh_rotation_drive_nm) AS n_gh_rotation_drive_nm, avg(c.gh_rotation_drive_nm) AS m_gh_rotation_drive_nm, avg(c.gh_rotation_drive_nm * c.gh_rotation_drive_nm) AS s_gh_rotation_drive_nm,
       count(c.elbow_flexion_drive_nm) AS n_elbow_flexion_drive_nm, avg(c.elbow_flexion_drive_nm) AS m_elbow_flexion_drive_nm, avg(c.elbow_flexion_drive_nm * c.elbow_flexion_drive_nm) AS s_elbow_flexion_drive_nm,
       count(c.elbow_flexion_biceps_nm) AS n_elbow_flexion_biceps_nm, avg(c.elbow_flexion_biceps_nm) AS m_elbow_flexion_biceps_nm, avg(c.elbow_flexion_biceps_nm * c.elbow_flexion_biceps_nm) AS s_elbow_flexion_biceps_nm,
       count(c.elbow_flexion_triceps_nm) AS n_elbow_flexion_triceps_nm, avg(c.elbow_flexion_triceps_nm) AS m_elbow_flexion_triceps_nm, avg(c.elbow_flexion_triceps_nm * c.elbow_flexion_triceps_nm) AS s_elbow_flexion_triceps_nm,
       count(c.gh_abduction_deltoid_nm) AS n_gh_abduction_deltoid_nm, avg(c.gh_abduction_deltoid_nm) AS m_gh_abduction_deltoid_nm, avg(c.gh_abduction_deltoid_nm * c.gh_abduction_deltoid_nm) AS s_gh_abduction_deltoid_nm,
       count(c.gh_horizontal_abduction_pectoralis_major_nm) AS n_gh_horizontal_abduction_pectoralis_major_nm, avg(c.gh_horizontal_abduction_pectoralis_major_nm) AS m_gh_horizontal_abduction_pectoralis_major_nm, avg(c.gh_horizontal_abduction_pectoralis_major_nm * c.gh_horizontal_abduction_pectoralis_major_nm) AS s_gh_horizontal_abduction_pectoralis_major_nm,
       count(c.gh_rotation_infraspinatus_nm) AS n_gh_rotation_infraspinatus_nm, avg(c.gh_rotation_infraspinatus_nm) AS m_gh_rotation_infraspinatus_nm, avg(c.gh_rotation_infraspinatus_nm * c.gh_rotation_infraspinatus_nm) AS s_gh_rotation_infraspinatus_nm
FROM cyc_rows c JOIN trial p ON p.id = c.trial_id AND p.kind = 'pitch' AND p.session_id IS NOT NULL
WHERE c.model = 'lagrange' AND p.pitch_type IS NOT NULL
GROUP BY p.pitch_type, c.point;

DROP VIEW IF EXISTS report_curve;
DROP VIEW IF EXISTS report_curve_mark;
CREATE VIEW report_curve_mark AS
SELECT p.pitch_type AS series, e.event AS label, avg(e.pct) AS pct
FROM trial_event e JOIN trial p ON p.id = e.trial_id AND p.kind = 'pitch' AND p.session_id IS NOT NULL
WHERE e.event IN ('MER', 'BR') AND p.pitch_type IS NOT NULL
GROUP BY p.pitch_type, e.event;

DROP VIEW IF EXISTS report_cycle_n;
CREATE VIEW report_cycle_n AS
SELECT t.pitch_type AS series, count(DISTINCT se.pitcher_id) AS pitchers, count(*) AS pitches
FROM trial t JOIN session se ON se.id = t.session_id
WHERE t.kind = 'pitch' AND t.pitch_type IS NOT NULL AND EXISTS (SELECT 1 FROM cycle c WHERE c.trial_id = t.id)
GROUP BY t.pitch_type;

DROP VIEW IF EXISTS report_cycle_moment_n;
CREATE VIEW report_cycle_moment_n AS
SELECT t.pitch_type AS series, count(DISTINCT se.pitcher_id) AS pitchers, count(*) AS pitches
FROM trial t JOIN session se ON se.id = t.session_id
WHERE t.kind = 'pitch' AND t.pitch_type IS NOT NULL
  AND EXISTS (SELECT 1 FROM cycle_moment c WHERE c.trial_id = t.id AND c.model = 'lagrange')
GROUP BY t.pitch_type;
