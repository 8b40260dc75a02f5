-- title: Table 2. Kinematics at foot contact, maximal external rotation and ball release
-- note: Mean +/- SD over pitches, by pitch type, in degrees with the clinical signs of
-- note: MODEL.md 3 (right-arm view for left-handers; external rotation negative).
--
-- report_kinematics: one row per quantity, event (FC, MER, BR) and pitch type: quantity,
-- event, pitch_type, pitches, deg_mean, deg_sd, and pct_mean (where the event falls in the
-- cycle).  Reads trial_event (the full-rate angles at each event) of pitching trials linked
-- to a pitcher (the trials of pitch_trial, read from trial directly: it is cheaper).
DROP VIEW IF EXISTS report_kinematics_long;
CREATE VIEW report_kinematics_long AS
WITH ev AS (
    SELECT p.pitch_type, e.* FROM trial_event e JOIN trial p ON p.id = e.trial_id AND p.kind = 'pitch' AND p.session_id IS NOT NULL
    WHERE e.event IN ('FC', 'MER', 'BR') AND p.pitch_type IS NOT NULL
)
SELECT pitch_type, event, pct, 1 AS ord, 'trunk tilt' AS quantity, trunk_tilt AS rad FROM ev
UNION ALL SELECT pitch_type, event, pct, 2, 'trunk lean', trunk_lean FROM ev
UNION ALL SELECT pitch_type, event, pct, 3, 'trunk rotation', trunk_rotation FROM ev
UNION ALL SELECT pitch_type, event, pct, 4, 'GH abduction', gh_abduction FROM ev
UNION ALL SELECT pitch_type, event, pct, 5, 'GH horizontal abduction', gh_horizontal_abduction FROM ev
UNION ALL SELECT pitch_type, event, pct, 6, 'GH rotation (internal +)', gh_rotation FROM ev
UNION ALL SELECT pitch_type, event, pct, 7, 'elbow flexion', elbow_flexion FROM ev
UNION ALL SELECT pitch_type, event, pct, 8, 'wrist flexion', wrist_flexion FROM ev;

DROP VIEW IF EXISTS report_kinematics;
CREATE VIEW report_kinematics AS
SELECT quantity, event, pitch_type, count(rad) AS pitches,
       avg(rad) * 57.29577951308232 AS deg_mean,
       57.29577951308232 * sqrt((sum(rad * rad) - sum(rad) * sum(rad) / count(rad)) / nullif(count(rad) - 1, 0)) AS deg_sd,
       avg(pct) AS pct_mean
FROM report_kinematics_long
GROUP BY ord, quantity, event, pitch_type
ORDER BY ord, CASE event WHEN 'FC' THEN 1 WHEN 'MER' THEN 2 ELSE 3 END, pitch_type;
