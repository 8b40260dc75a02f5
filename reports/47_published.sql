-- title: Table 4c. The cohort beside published ranges of adult pitchers
-- note: Mean +/- SD over pitches (n: pitches with the value), by pitch type, beside the range
-- note: published for fastballs of adult pitchers (Fleisig et al. 1995, 1999; Werner et al. 1993;
-- note: Dillman et al. 1993; Escamilla et al. 1998; Fleisig et al. 2006 and 2013 for pitch types:
-- note: curveballs and change-ups slower, their varus and internal-rotation moments a few N m
-- note: lower). Angles, velocities and the two late-cocking moments are poi's (sql/poi.sql); the
-- note: ball speed is the trial's (trials.csv); the loads after release are the Newtonian
-- note: model's over the 101-point cycle from BR to MIR (so slightly below their full-rate peaks);
-- note: the shoulder's transverse moment is the largest of |M.x_h| and |M.y_h| over FC..MIR,
-- note: which no published joint moment lets pass 150 N m. The hand end's own speed at release
-- note: is not stored (tests/test_synth_published.c computes it from the Newtonian pass: 26 +/- 2
-- note: m/s on the synthetic fastballs, below the published 33-42).
--
-- report_published: metric, unit, published_low, published_high, pitch_type, pitches, mean, sd.
-- Pitching trials linked to a pitcher with a pitch type; loads need `compute --model newton`.
DROP VIEW IF EXISTS report_published_long;
CREATE VIEW report_published_long AS
WITH pp AS (
    SELECT p.*, t.ball_speed_mps FROM poi p JOIN trial t ON t.id = p.trial_id
    WHERE t.session_id IS NOT NULL AND p.pitch_type IS NOT NULL
),
br AS (
    SELECT e.trial_id, e.pct FROM trial_event e WHERE e.event = 'BR'
),
-- The two load peaks in one pass over the Newtonian cycle rows of cycle_load: the compressive
-- force after BR in % body weight is cycle_load_normalised's shoulder_force_z_pct_bw,
-- 100 F / (m g), taken of the largest F (a positive scale preserves the order of doubles,
-- so it is the same number as the largest scaled value), NULL without the mass, gravity or
-- a row after BR, as the normalised view's inner joins give.
loads AS (
    SELECT c.trial_id,
           100.0 * max(CASE WHEN c.pct >= br.pct THEN c.shoulder_force_z_n END) / (d.body_mass_kg * g.value)
               AS compression_pct_bw,
           max(max(abs(c.shoulder_moment_x_nm), abs(c.shoulder_moment_y_nm))) AS moment_nm
    FROM cycle_load c LEFT JOIN br ON br.trial_id = c.trial_id
    LEFT JOIN trial_dynamics d ON d.trial_id = c.trial_id AND d.model = c.model
    LEFT JOIN (SELECT value FROM model_param WHERE name = 'gravity') g
    WHERE c.model = 'newton' GROUP BY c.trial_id
),
habd AS (
    SELECT c.trial_id, max(c.gh_horizontal_abduction_net_nm) AS habd_nm
    FROM cycle_moment c JOIN br ON br.trial_id = c.trial_id
    WHERE c.model = 'newton' AND c.pct >= br.pct GROUP BY c.trial_id
)
SELECT pitch_type, 1 AS ord, 'elbow flexion at foot contact (elbow_flexion_fp)' AS metric, 'deg' AS unit, 85 AS lo, 100 AS hi, elbow_flexion_fp AS value FROM pp
UNION ALL SELECT pitch_type, 2, 'elbow flexion at MER (elbow_flexion_mer)', 'deg', 90, 100, elbow_flexion_mer FROM pp
UNION ALL SELECT pitch_type, 3, 'maximal external rotation', 'deg', 165, 180, max_shoulder_external_rotation FROM pp
UNION ALL SELECT pitch_type, 4, 'peak trunk rotation velocity', 'deg/s', 950, 1300, max_torso_rotational_velo FROM pp
UNION ALL SELECT pitch_type, 5, 'peak shoulder internal-rotation velocity', 'deg/s', 4500, 7500, max_shoulder_internal_rotational_velo FROM pp
UNION ALL SELECT pitch_type, 6, 'peak elbow extension velocity', 'deg/s', 2000, 2800, max_elbow_extension_velo FROM pp
UNION ALL SELECT pitch_type, 7, 'ball speed', 'm/s', 33, 42, ball_speed_mps FROM pp
UNION ALL SELECT pitch_type, 8, 'peak shoulder internal-rotation moment', 'N m', 60, 120, shoulder_internal_rotation_moment FROM pp
UNION ALL SELECT pitch_type, 9, 'peak elbow varus moment', 'N m', 60, 120, elbow_varus_moment FROM pp
UNION ALL SELECT pp.pitch_type, 10, 'shoulder compressive force after BR', '% BW', 80, 130, a.compression_pct_bw FROM pp LEFT JOIN loads a ON a.trial_id = pp.trial_id
UNION ALL SELECT pp.pitch_type, 11, 'horizontal-abduction moment after BR', 'N m', 70, 120, h.habd_nm FROM pp LEFT JOIN habd h ON h.trial_id = pp.trial_id
UNION ALL SELECT pp.pitch_type, 12, 'shoulder transverse moment (M.x_h, M.y_h, absolute)', 'N m', 0, 150, x.moment_nm FROM pp LEFT JOIN loads x ON x.trial_id = pp.trial_id;

DROP VIEW IF EXISTS report_published;
CREATE VIEW report_published AS
SELECT l.metric, l.unit, l.lo AS published_low, l.hi AS published_high, l.pitch_type, count(l.value) AS pitches,
       avg(l.value) AS mean,
       sqrt((sum(l.value * l.value) - sum(l.value) * sum(l.value) / count(l.value)) / nullif(count(l.value) - 1, 0)) AS sd
FROM report_published_long l
GROUP BY l.ord, l.metric, l.unit, l.lo, l.hi, l.pitch_type
ORDER BY l.ord, l.pitch_type;
