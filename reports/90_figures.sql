-- title: Figures
-- note: Group mean +/- SD curves over the pitch cycle by pitch type, with each type's mean
-- note: MER and BR marked (dissertation Figs. 106-124).
--
-- report_curve: figure, title, ylabel, series (pitch type), pct, mean, sd, one row per
-- figure, pitch type and cycle point.  Angles in degrees from `cycle`; moments in N m from
-- `cycle_moment` of the lagrange model (net, drive, and each muscle on the coordinate it
-- mainly moves).  report_curve_mark: figure, series, label ('MER', 'BR'), pct.
-- The statistics are taken in one pass over each table (count, mean and mean square of
-- every column per pitch type and point) and only then turned into one row per figure, so
-- the report reads the cycle tables once however many figures there are.
DROP VIEW IF EXISTS report_curve_angle_stats;
CREATE VIEW report_curve_angle_stats AS
SELECT p.pitch_type, c.point, avg(c.pct) AS pct,
       count(c.trunk_tilt) AS n_trunk_tilt, avg(c.trunk_tilt) AS m_trunk_tilt, avg(c.trunk_tilt * c.trunk_tilt) AS s_trunk_tilt,
       count(c.trunk_lean) AS n_trunk_lean, avg(c.trunk_lean) AS m_trunk_lean, avg(c.trunk_lean * c.trunk_lean) AS s_trunk_lean,
       count(c.trunk_rotation) AS n_trunk_rotation, avg(c.trunk_rotation) AS m_trunk_rotation, avg(c.trunk_rotation * c.trunk_rotation) AS s_trunk_rotation,
       count(c.gh_abduction) AS n_gh_abduction, avg(c.gh_abduction) AS m_gh_abduction, avg(c.gh_abduction * c.gh_abduction) AS s_gh_abduction,
       count(c.gh_horizontal_abduction) AS n_gh_horizontal_abduction, avg(c.gh_horizontal_abduction) AS m_gh_horizontal_abduction, avg(c.gh_horizontal_abduction * c.gh_horizontal_abduction) AS s_gh_horizontal_abduction,
       count(c.gh_rotation) AS n_gh_rotation, avg(c.gh_rotation) AS m_gh_rotation, avg(c.gh_rotation * c.gh_rotation) AS s_gh_rotation,
       count(c.elbow_flexion) AS n_elbow_flexion, avg(c.elbow_flexion) AS m_elbow_flexion, avg(c.elbow_flexion * c.elbow_flexion) AS s_elbow_flexion
FROM cycle c JOIN trial p ON p.id = c.trial_id AND p.kind = 'pitch' AND p.session_id IS NOT NULL WHERE p.pitch_type IS NOT NULL
GROUP BY p.pitch_type, c.point;

DROP VIEW IF EXISTS report_curve_moment_stats;
CREATE VIEW report_curve_moment_stats AS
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
FROM cycle_moment c JOIN trial p ON p.id = c.trial_id AND p.kind = 'pitch' AND p.session_id IS NOT NULL
WHERE c.model = 'lagrange' AND p.pitch_type IS NOT NULL
GROUP BY p.pitch_type, c.point;

DROP VIEW IF EXISTS report_curve;
CREATE VIEW report_curve AS
WITH report_curve_angle_stats AS MATERIALIZED (SELECT * FROM main.report_curve_angle_stats),
     report_curve_moment_stats AS MATERIALIZED (SELECT * FROM main.report_curve_moment_stats)
SELECT 'angle_trunk_tilt' AS figure, 'Trunk tilt (anterior +)' AS title, 'deg' AS ylabel, pitch_type AS series, pct, 57.29577951308232 * m_trunk_tilt AS mean,
       57.29577951308232 * sqrt(max(s_trunk_tilt - m_trunk_tilt * m_trunk_tilt, 0) * n_trunk_tilt / nullif(n_trunk_tilt - 1, 0)) AS sd FROM report_curve_angle_stats
UNION ALL SELECT 'angle_trunk_lean' AS figure, 'Trunk lean (away from the throwing arm +)' AS title, 'deg' AS ylabel, pitch_type AS series, pct, 57.29577951308232 * m_trunk_lean AS mean,
       57.29577951308232 * sqrt(max(s_trunk_lean - m_trunk_lean * m_trunk_lean, 0) * n_trunk_lean / nullif(n_trunk_lean - 1, 0)) AS sd FROM report_curve_angle_stats
UNION ALL SELECT 'angle_trunk_rotation' AS figure, 'Trunk rotation (toward the throw +)' AS title, 'deg' AS ylabel, pitch_type AS series, pct, 57.29577951308232 * m_trunk_rotation AS mean,
       57.29577951308232 * sqrt(max(s_trunk_rotation - m_trunk_rotation * m_trunk_rotation, 0) * n_trunk_rotation / nullif(n_trunk_rotation - 1, 0)) AS sd FROM report_curve_angle_stats
UNION ALL SELECT 'angle_gh_abduction' AS figure, 'GH abduction' AS title, 'deg' AS ylabel, pitch_type AS series, pct, 57.29577951308232 * m_gh_abduction AS mean,
       57.29577951308232 * sqrt(max(s_gh_abduction - m_gh_abduction * m_gh_abduction, 0) * n_gh_abduction / nullif(n_gh_abduction - 1, 0)) AS sd FROM report_curve_angle_stats
UNION ALL SELECT 'angle_gh_horizontal_abduction' AS figure, 'GH horizontal abduction' AS title, 'deg' AS ylabel, pitch_type AS series, pct, 57.29577951308232 * m_gh_horizontal_abduction AS mean,
       57.29577951308232 * sqrt(max(s_gh_horizontal_abduction - m_gh_horizontal_abduction * m_gh_horizontal_abduction, 0) * n_gh_horizontal_abduction / nullif(n_gh_horizontal_abduction - 1, 0)) AS sd FROM report_curve_angle_stats
UNION ALL SELECT 'angle_gh_rotation' AS figure, 'GH rotation (internal +)' AS title, 'deg' AS ylabel, pitch_type AS series, pct, 57.29577951308232 * m_gh_rotation AS mean,
       57.29577951308232 * sqrt(max(s_gh_rotation - m_gh_rotation * m_gh_rotation, 0) * n_gh_rotation / nullif(n_gh_rotation - 1, 0)) AS sd FROM report_curve_angle_stats
UNION ALL SELECT 'angle_elbow_flexion' AS figure, 'Elbow flexion' AS title, 'deg' AS ylabel, pitch_type AS series, pct, 57.29577951308232 * m_elbow_flexion AS mean,
       57.29577951308232 * sqrt(max(s_elbow_flexion - m_elbow_flexion * m_elbow_flexion, 0) * n_elbow_flexion / nullif(n_elbow_flexion - 1, 0)) AS sd FROM report_curve_angle_stats
UNION ALL SELECT 'moment_gh_abduction_net', 'GH abduction moment (net)', 'N m', pitch_type, pct, m_gh_abduction_net_nm,
       sqrt(max(s_gh_abduction_net_nm - m_gh_abduction_net_nm * m_gh_abduction_net_nm, 0) * n_gh_abduction_net_nm / nullif(n_gh_abduction_net_nm - 1, 0)) FROM report_curve_moment_stats
UNION ALL SELECT 'moment_gh_horizontal_abduction_net', 'GH horizontal abduction moment (net)', 'N m', pitch_type, pct, m_gh_horizontal_abduction_net_nm,
       sqrt(max(s_gh_horizontal_abduction_net_nm - m_gh_horizontal_abduction_net_nm * m_gh_horizontal_abduction_net_nm, 0) * n_gh_horizontal_abduction_net_nm / nullif(n_gh_horizontal_abduction_net_nm - 1, 0)) FROM report_curve_moment_stats
UNION ALL SELECT 'moment_gh_rotation_net', 'GH internal-rotation moment (net)', 'N m', pitch_type, pct, m_gh_rotation_net_nm,
       sqrt(max(s_gh_rotation_net_nm - m_gh_rotation_net_nm * m_gh_rotation_net_nm, 0) * n_gh_rotation_net_nm / nullif(n_gh_rotation_net_nm - 1, 0)) FROM report_curve_moment_stats
UNION ALL SELECT 'moment_elbow_flexion_net', 'Elbow flexion moment (net)', 'N m', pitch_type, pct, m_elbow_flexion_net_nm,
       sqrt(max(s_elbow_flexion_net_nm - m_elbow_flexion_net_nm * m_elbow_flexion_net_nm, 0) * n_elbow_flexion_net_nm / nullif(n_elbow_flexion_net_nm - 1, 0)) FROM report_curve_moment_stats
UNION ALL SELECT 'moment_gh_abduction_drive', 'GH abduction moment with muscle elements (drive)', 'N m', pitch_type, pct, m_gh_abduction_drive_nm,
       sqrt(max(s_gh_abduction_drive_nm - m_gh_abduction_drive_nm * m_gh_abduction_drive_nm, 0) * n_gh_abduction_drive_nm / nullif(n_gh_abduction_drive_nm - 1, 0)) FROM report_curve_moment_stats
UNION ALL SELECT 'moment_gh_horizontal_abduction_drive', 'GH horizontal abduction moment with muscle elements (drive)', 'N m', pitch_type, pct, m_gh_horizontal_abduction_drive_nm,
       sqrt(max(s_gh_horizontal_abduction_drive_nm - m_gh_horizontal_abduction_drive_nm * m_gh_horizontal_abduction_drive_nm, 0) * n_gh_horizontal_abduction_drive_nm / nullif(n_gh_horizontal_abduction_drive_nm - 1, 0)) FROM report_curve_moment_stats
UNION ALL SELECT 'moment_gh_rotation_drive', 'GH internal-rotation moment with muscle elements (drive)', 'N m', pitch_type, pct, m_gh_rotation_drive_nm,
       sqrt(max(s_gh_rotation_drive_nm - m_gh_rotation_drive_nm * m_gh_rotation_drive_nm, 0) * n_gh_rotation_drive_nm / nullif(n_gh_rotation_drive_nm - 1, 0)) FROM report_curve_moment_stats
UNION ALL SELECT 'moment_elbow_flexion_drive', 'Elbow flexion moment with muscle elements (drive)', 'N m', pitch_type, pct, m_elbow_flexion_drive_nm,
       sqrt(max(s_elbow_flexion_drive_nm - m_elbow_flexion_drive_nm * m_elbow_flexion_drive_nm, 0) * n_elbow_flexion_drive_nm / nullif(n_elbow_flexion_drive_nm - 1, 0)) FROM report_curve_moment_stats
UNION ALL SELECT 'muscle_biceps', 'Biceps moment on elbow flexion', 'N m', pitch_type, pct, m_elbow_flexion_biceps_nm,
       sqrt(max(s_elbow_flexion_biceps_nm - m_elbow_flexion_biceps_nm * m_elbow_flexion_biceps_nm, 0) * n_elbow_flexion_biceps_nm / nullif(n_elbow_flexion_biceps_nm - 1, 0)) FROM report_curve_moment_stats
UNION ALL SELECT 'muscle_triceps', 'Triceps moment on elbow flexion', 'N m', pitch_type, pct, m_elbow_flexion_triceps_nm,
       sqrt(max(s_elbow_flexion_triceps_nm - m_elbow_flexion_triceps_nm * m_elbow_flexion_triceps_nm, 0) * n_elbow_flexion_triceps_nm / nullif(n_elbow_flexion_triceps_nm - 1, 0)) FROM report_curve_moment_stats
UNION ALL SELECT 'muscle_deltoid', 'Deltoid moment on GH abduction', 'N m', pitch_type, pct, m_gh_abduction_deltoid_nm,
       sqrt(max(s_gh_abduction_deltoid_nm - m_gh_abduction_deltoid_nm * m_gh_abduction_deltoid_nm, 0) * n_gh_abduction_deltoid_nm / nullif(n_gh_abduction_deltoid_nm - 1, 0)) FROM report_curve_moment_stats
UNION ALL SELECT 'muscle_pectoralis_major', 'Pectoralis major moment on GH horizontal abduction', 'N m', pitch_type, pct, m_gh_horizontal_abduction_pectoralis_major_nm,
       sqrt(max(s_gh_horizontal_abduction_pectoralis_major_nm - m_gh_horizontal_abduction_pectoralis_major_nm * m_gh_horizontal_abduction_pectoralis_major_nm, 0) * n_gh_horizontal_abduction_pectoralis_major_nm / nullif(n_gh_horizontal_abduction_pectoralis_major_nm - 1, 0)) FROM report_curve_moment_stats
UNION ALL SELECT 'muscle_infraspinatus', 'Infraspinatus moment on GH rotation', 'N m', pitch_type, pct, m_gh_rotation_infraspinatus_nm,
       sqrt(max(s_gh_rotation_infraspinatus_nm - m_gh_rotation_infraspinatus_nm * m_gh_rotation_infraspinatus_nm, 0) * n_gh_rotation_infraspinatus_nm / nullif(n_gh_rotation_infraspinatus_nm - 1, 0)) FROM report_curve_moment_stats;

DROP VIEW IF EXISTS report_curve_mark;
CREATE VIEW report_curve_mark AS
WITH ev AS (SELECT p.pitch_type, e.event, avg(e.pct) AS pct FROM trial_event e JOIN trial p ON p.id = e.trial_id AND p.kind = 'pitch' AND p.session_id IS NOT NULL
            WHERE e.event IN ('MER', 'BR') AND p.pitch_type IS NOT NULL GROUP BY p.pitch_type, e.event),
figs(figure) AS (VALUES ('angle_trunk_tilt'), ('angle_trunk_lean'), ('angle_trunk_rotation'), ('angle_gh_abduction'), ('angle_gh_horizontal_abduction'), ('angle_gh_rotation'), ('angle_elbow_flexion'), ('moment_gh_abduction_net'), ('moment_gh_horizontal_abduction_net'), ('moment_gh_rotation_net'), ('moment_elbow_flexion_net'), ('moment_gh_abduction_drive'), ('moment_gh_horizontal_abduction_drive'), ('moment_gh_rotation_drive'), ('moment_elbow_flexion_drive'), ('muscle_biceps'), ('muscle_triceps'), ('muscle_deltoid'), ('muscle_pectoralis_major'), ('muscle_infraspinatus'))
SELECT figs.figure, ev.pitch_type AS series, ev.pitch_type || ' ' || ev.event AS label, ev.pct
FROM figs, ev;
