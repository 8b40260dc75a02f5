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
CREATE VIEW pitch_dataset AS
SELECT ps.*,
       l.body_mass_kg,
       n.peak_gh_ir_net_nm AS newton_peak_gh_ir_net_nm,
       n.peak_elbow_flexion_net_nm AS newton_peak_elbow_flexion_net_nm
FROM pitch_summary ps
JOIN moment_summary l ON l.trial_id = ps.trial_id AND l.model = 'lagrange'
LEFT JOIN moment_summary n ON n.trial_id = ps.trial_id AND n.model = 'newton';
