-- title: Figures
-- note: Group mean +/- SD curves over the pitch cycle by pitch type, with each type's mean
-- note: MER and BR marked (dissertation Figs. 106-124).
--
-- report_curve: figure, title, ylabel, series (pitch type), pct, mean, sd, one row per
-- figure, pitch type and cycle point.  Angles in degrees from `cycle`; moments in N m from
-- `cycle_moment` of the lagrange model (net, drive, and each muscle on the coordinate it
-- mainly moves).  report_curve_mark: figure, series, label ('MER', 'BR'), pct.
DROP VIEW IF EXISTS report_curve_long;
CREATE VIEW report_curve_long AS
WITH a AS (SELECT p.pitch_type, c.* FROM cycle c JOIN pitch_trial p ON p.trial_id = c.trial_id WHERE p.pitch_type IS NOT NULL),
m AS (SELECT p.pitch_type, c.* FROM cycle_moment c JOIN pitch_trial p ON p.trial_id = c.trial_id
      WHERE c.model = 'lagrange' AND p.pitch_type IS NOT NULL)
SELECT pitch_type, point, pct, 'angle_trunk_tilt' AS figure, 'Trunk tilt (anterior +)' AS title, 'deg' AS ylabel, trunk_tilt * 57.29577951308232 AS v FROM a
UNION ALL SELECT pitch_type, point, pct, 'angle_trunk_lean', 'Trunk lean (away from the throwing arm +)', 'deg', trunk_lean * 57.29577951308232 FROM a
UNION ALL SELECT pitch_type, point, pct, 'angle_trunk_rotation', 'Trunk rotation (toward the throw +)', 'deg', trunk_rotation * 57.29577951308232 FROM a
UNION ALL SELECT pitch_type, point, pct, 'angle_gh_abduction', 'GH abduction', 'deg', gh_abduction * 57.29577951308232 FROM a
UNION ALL SELECT pitch_type, point, pct, 'angle_gh_horizontal_abduction', 'GH horizontal abduction', 'deg', gh_horizontal_abduction * 57.29577951308232 FROM a
UNION ALL SELECT pitch_type, point, pct, 'angle_gh_rotation', 'GH rotation (internal +)', 'deg', gh_rotation * 57.29577951308232 FROM a
UNION ALL SELECT pitch_type, point, pct, 'angle_elbow_flexion', 'Elbow flexion', 'deg', elbow_flexion * 57.29577951308232 FROM a
UNION ALL SELECT pitch_type, point, pct, 'moment_gh_abduction_net', 'GH abduction moment (net)', 'N m', gh_abduction_net_nm FROM m
UNION ALL SELECT pitch_type, point, pct, 'moment_gh_horizontal_abduction_net', 'GH horizontal abduction moment (net)', 'N m', gh_horizontal_abduction_net_nm FROM m
UNION ALL SELECT pitch_type, point, pct, 'moment_gh_rotation_net', 'GH internal-rotation moment (net)', 'N m', gh_rotation_net_nm FROM m
UNION ALL SELECT pitch_type, point, pct, 'moment_elbow_flexion_net', 'Elbow flexion moment (net)', 'N m', elbow_flexion_net_nm FROM m
UNION ALL SELECT pitch_type, point, pct, 'moment_gh_abduction_drive', 'GH abduction moment with muscle elements (drive)', 'N m', gh_abduction_drive_nm FROM m
UNION ALL SELECT pitch_type, point, pct, 'moment_gh_horizontal_abduction_drive', 'GH horizontal abduction moment with muscle elements (drive)', 'N m', gh_horizontal_abduction_drive_nm FROM m
UNION ALL SELECT pitch_type, point, pct, 'moment_gh_rotation_drive', 'GH internal-rotation moment with muscle elements (drive)', 'N m', gh_rotation_drive_nm FROM m
UNION ALL SELECT pitch_type, point, pct, 'moment_elbow_flexion_drive', 'Elbow flexion moment with muscle elements (drive)', 'N m', elbow_flexion_drive_nm FROM m
UNION ALL SELECT pitch_type, point, pct, 'muscle_biceps', 'Biceps moment on elbow flexion', 'N m', elbow_flexion_biceps_nm FROM m
UNION ALL SELECT pitch_type, point, pct, 'muscle_triceps', 'Triceps moment on elbow flexion', 'N m', elbow_flexion_triceps_nm FROM m
UNION ALL SELECT pitch_type, point, pct, 'muscle_deltoid', 'Deltoid moment on GH abduction', 'N m', gh_abduction_deltoid_nm FROM m
UNION ALL SELECT pitch_type, point, pct, 'muscle_pectoralis_major', 'Pectoralis major moment on GH horizontal abduction', 'N m', gh_horizontal_abduction_pectoralis_major_nm FROM m
UNION ALL SELECT pitch_type, point, pct, 'muscle_infraspinatus', 'Infraspinatus moment on GH rotation', 'N m', gh_rotation_infraspinatus_nm FROM m;

DROP VIEW IF EXISTS report_curve;
CREATE VIEW report_curve AS
SELECT figure, title, ylabel, pitch_type AS series, avg(pct) AS pct, avg(v) AS mean,
       sqrt((sum(v * v) - sum(v) * sum(v) / count(v)) / nullif(count(v) - 1, 0)) AS sd
FROM report_curve_long GROUP BY figure, title, ylabel, pitch_type, point;

DROP VIEW IF EXISTS report_curve_mark;
CREATE VIEW report_curve_mark AS
WITH ev AS (SELECT p.pitch_type, e.event, avg(e.pct) AS pct FROM trial_event e JOIN pitch_trial p ON p.trial_id = e.trial_id
            WHERE e.event IN ('MER', 'BR') AND p.pitch_type IS NOT NULL GROUP BY p.pitch_type, e.event)
SELECT f.figure, ev.pitch_type AS series, ev.pitch_type || ' ' || ev.event AS label, ev.pct
FROM (SELECT DISTINCT figure FROM report_curve_long) f, ev;
