-- study_views.sql - the modelling dataset of a pitching study: kinematics and moments of
-- every pitch in one row (MODEL.md 9).  Re-created by db.c whenever this file changes.
--
-- pitch_dataset: one row per pitching trial with kinematics and Lagrangian moments: every
--   column of pitch_summary (pitcher, throws, pitch_type, ball_speed_mph, the kinematics at
--   FC/MER/BR, peak velocities, and the 'lagrange' moment peaks of trial_summary), the body
--   mass the dynamics used, plus newton_peak_gh_ir_net_nm and newton_peak_elbow_flexion_net_nm
--   from the 'newton' model (NULL when that model was not computed).  Trials without
--   Lagrangian moments are left out.  The report's fits read this view.
DROP VIEW IF EXISTS pitch_dataset;
-- The Lagrangian peaks come with pitch_summary; the rows and the two Newton-Euler peaks are
-- those moment_summary would give (a 'lagrange' row: dynamics 'ok' with cycle rows; a 'newton'
-- row likewise, else NULL; the peak the largest value, the first point on a tie), read per
-- trial here instead of joining moment_summary twice more, which evaluated the peaks of every
-- trial and model for each join (two thirds of the view's time on the full demo cohort).
CREATE VIEW pitch_dataset AS
SELECT ps.*,
       l.body_mass_kg,
       (SELECT c.gh_rotation_net_nm FROM cycle_moment c WHERE c.trial_id = n.trial_id AND c.model = 'newton'
          AND c.gh_rotation_net_nm IS NOT NULL
          ORDER BY c.gh_rotation_net_nm DESC, c.point LIMIT 1) AS newton_peak_gh_ir_net_nm,
       (SELECT c.elbow_flexion_net_nm FROM cycle_moment c WHERE c.trial_id = n.trial_id AND c.model = 'newton'
          AND c.elbow_flexion_net_nm IS NOT NULL
          ORDER BY c.elbow_flexion_net_nm DESC, c.point LIMIT 1) AS newton_peak_elbow_flexion_net_nm
FROM pitch_summary ps
JOIN trial_dynamics l ON l.trial_id = ps.trial_id AND l.model = 'lagrange' AND l.status = 'ok'
     AND EXISTS (SELECT 1 FROM cycle_moment c WHERE c.trial_id = l.trial_id AND c.model = 'lagrange')
LEFT JOIN trial_dynamics n ON n.trial_id = ps.trial_id AND n.model = 'newton' AND n.status = 'ok'
     AND EXISTS (SELECT 1 FROM cycle_moment c WHERE c.trial_id = n.trial_id AND c.model = 'newton');
