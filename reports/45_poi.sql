-- title: Table 4b. OpenBiomechanics point-of-interest metrics by pitch type
-- layout: compare
-- compare: t4b_max_shoulder_internal_rotational_velo | report_poi_dataset | max_shoulder_internal_rotational_velo | pitch_type | pitcher
-- compare: t4b_max_elbow_extension_velo | report_poi_dataset | max_elbow_extension_velo | pitch_type | pitcher
-- compare: t4b_max_torso_rotational_velo | report_poi_dataset | max_torso_rotational_velo | pitch_type | pitcher
-- compare: t4b_max_shoulder_external_rotation | report_poi_dataset | max_shoulder_external_rotation | pitch_type | pitcher
-- compare: t4b_max_elbow_flexion | report_poi_dataset | max_elbow_flexion | pitch_type | pitcher
-- compare: t4b_max_shoulder_horizontal_abduction | report_poi_dataset | max_shoulder_horizontal_abduction | pitch_type | pitcher
-- compare: t4b_shoulder_abduction_fp | report_poi_dataset | shoulder_abduction_fp | pitch_type | pitcher
-- compare: t4b_shoulder_horizontal_abduction_fp | report_poi_dataset | shoulder_horizontal_abduction_fp | pitch_type | pitcher
-- compare: t4b_shoulder_external_rotation_fp | report_poi_dataset | shoulder_external_rotation_fp | pitch_type | pitcher
-- compare: t4b_elbow_flexion_fp | report_poi_dataset | elbow_flexion_fp | pitch_type | pitcher
-- compare: t4b_elbow_pronation_fp | report_poi_dataset | elbow_pronation_fp | pitch_type | pitcher
-- compare: t4b_torso_anterior_tilt_fp | report_poi_dataset | torso_anterior_tilt_fp | pitch_type | pitcher
-- compare: t4b_torso_lateral_tilt_fp | report_poi_dataset | torso_lateral_tilt_fp | pitch_type | pitcher
-- compare: t4b_torso_rotation_fp | report_poi_dataset | torso_rotation_fp | pitch_type | pitcher
-- compare: t4b_shoulder_abduction_mer | report_poi_dataset | shoulder_abduction_mer | pitch_type | pitcher
-- compare: t4b_shoulder_horizontal_abduction_mer | report_poi_dataset | shoulder_horizontal_abduction_mer | pitch_type | pitcher
-- compare: t4b_shoulder_external_rotation_mer | report_poi_dataset | shoulder_external_rotation_mer | pitch_type | pitcher
-- compare: t4b_elbow_flexion_mer | report_poi_dataset | elbow_flexion_mer | pitch_type | pitcher
-- compare: t4b_elbow_pronation_mer | report_poi_dataset | elbow_pronation_mer | pitch_type | pitcher
-- compare: t4b_torso_anterior_tilt_mer | report_poi_dataset | torso_anterior_tilt_mer | pitch_type | pitcher
-- compare: t4b_torso_lateral_tilt_mer | report_poi_dataset | torso_lateral_tilt_mer | pitch_type | pitcher
-- compare: t4b_torso_rotation_mer | report_poi_dataset | torso_rotation_mer | pitch_type | pitcher
-- compare: t4b_shoulder_abduction_br | report_poi_dataset | shoulder_abduction_br | pitch_type | pitcher
-- compare: t4b_shoulder_horizontal_abduction_br | report_poi_dataset | shoulder_horizontal_abduction_br | pitch_type | pitcher
-- compare: t4b_shoulder_external_rotation_br | report_poi_dataset | shoulder_external_rotation_br | pitch_type | pitcher
-- compare: t4b_elbow_flexion_br | report_poi_dataset | elbow_flexion_br | pitch_type | pitcher
-- compare: t4b_elbow_pronation_br | report_poi_dataset | elbow_pronation_br | pitch_type | pitcher
-- compare: t4b_torso_anterior_tilt_br | report_poi_dataset | torso_anterior_tilt_br | pitch_type | pitcher
-- compare: t4b_torso_lateral_tilt_br | report_poi_dataset | torso_lateral_tilt_br | pitch_type | pitcher
-- compare: t4b_torso_rotation_br | report_poi_dataset | torso_rotation_br | pitch_type | pitcher
-- compare: t4b_elbow_varus_moment | report_poi_dataset | elbow_varus_moment | pitch_type | pitcher
-- compare: t4b_shoulder_internal_rotation_moment | report_poi_dataset | shoulder_internal_rotation_moment | pitch_type | pitcher
-- compare: t4b_arm_slot | report_poi_dataset | arm_slot | pitch_type | pitcher
-- compare: t4b_shoulder_transfer_fp_br | report_poi_dataset | shoulder_transfer_fp_br | pitch_type | pitcher
-- compare: t4b_shoulder_generation_fp_br | report_poi_dataset | shoulder_generation_fp_br | pitch_type | pitcher
-- compare: t4b_shoulder_absorption_fp_br | report_poi_dataset | shoulder_absorption_fp_br | pitch_type | pitcher
-- compare: t4b_elbow_transfer_fp_br | report_poi_dataset | elbow_transfer_fp_br | pitch_type | pitcher
-- compare: t4b_elbow_generation_fp_br | report_poi_dataset | elbow_generation_fp_br | pitch_type | pitcher
-- compare: t4b_elbow_absorption_fp_br | report_poi_dataset | elbow_absorption_fp_br | pitch_type | pitcher
-- compare: t4b_thorax_distal_transfer_fp_br | report_poi_dataset | thorax_distal_transfer_fp_br | pitch_type | pitcher
-- note: Mean +/- SD over pitches per pitch type (n: pitches, pitchers in parentheses), under the
-- note: column names of Driveline's OpenBiomechanics poi_metrics.csv, each with its unit (views
-- note: poi and poi_lower_body, sql/poi.sql and sql/poi_lower_body.sql, which state each
-- note: definition and how it differs from OBP's Visual3D model), and per metric the mixed model
-- note: metric ~ pitch_type + (1 | pitcher): every pairwise contrast (left minus right column),
-- note: 95 % CI and p unadjusted and Tukey-adjusted (Satterthwaite df), as Tables 2 and 4. Loads
-- note: and energies are the Newtonian model's (ball on), empty until it is computed (the lower
-- note: body is the next table); fp is the 100 % body-weight foot plant when found, else foot
-- note: contact. A metric no pitch carries has no row (its plan step is reported as not
-- note: fitted).
--
-- report_poi_dataset: one row per pitch (poi, with poi_lower_body's columns where the trial has
-- them) linked to a pitcher with a pitch type: pitcher, pitch_type, trial_id and every metric of
-- this table and the next (46_poi_lower_body.sql) under OBP's name.  The plan's comparisons read it;
-- the report evaluates it once for both tables (`-- once:`, reports/report.h).
-- once: report_poi_dataset
-- report_poi_long: one row per pitch and metric: pitcher, pitch_type, ord, metric (OBP's name),
-- unit, value.
-- report_poi: the comparison table (layout compare; reports/report.h): level rows (quantity
-- "metric (unit)", level (pitch type), level_ord (report_pitch_type), n (pitches with the metric),
-- n_groups (their pitchers), mean, sd, over every pitch with the metric, fitted or not; none for
-- a metric without a value) and below
-- them the contrasts of the metric's plan step t4b_<metric> when it is fitted.
DROP VIEW IF EXISTS report_poi_dataset;
CREATE VIEW report_poi_dataset AS
SELECT pi.code AS pitcher, p.pitch_type, p.trial_id,
       p.max_shoulder_internal_rotational_velo,
       p.max_elbow_extension_velo,
       p.max_torso_rotational_velo,
       p.max_shoulder_external_rotation,
       p.max_elbow_flexion,
       p.max_shoulder_horizontal_abduction,
       p.shoulder_abduction_fp,
       p.shoulder_horizontal_abduction_fp,
       p.shoulder_external_rotation_fp,
       p.elbow_flexion_fp,
       p.elbow_pronation_fp,
       p.torso_anterior_tilt_fp,
       p.torso_lateral_tilt_fp,
       p.torso_rotation_fp,
       p.shoulder_abduction_mer,
       p.shoulder_horizontal_abduction_mer,
       p.shoulder_external_rotation_mer,
       p.elbow_flexion_mer,
       p.elbow_pronation_mer,
       p.torso_anterior_tilt_mer,
       p.torso_lateral_tilt_mer,
       p.torso_rotation_mer,
       p.shoulder_abduction_br,
       p.shoulder_horizontal_abduction_br,
       p.shoulder_external_rotation_br,
       p.elbow_flexion_br,
       p.elbow_pronation_br,
       p.torso_anterior_tilt_br,
       p.torso_lateral_tilt_br,
       p.torso_rotation_br,
       p.elbow_varus_moment,
       p.shoulder_internal_rotation_moment,
       p.arm_slot,
       p.shoulder_transfer_fp_br,
       p.shoulder_generation_fp_br,
       p.shoulder_absorption_fp_br,
       p.elbow_transfer_fp_br,
       p.elbow_generation_fp_br,
       p.elbow_absorption_fp_br,
       p.thorax_distal_transfer_fp_br,
       b.stride_length,
       b.stride_angle,
       b.pelvis_anterior_tilt_fp,
       b.pelvis_lateral_tilt_fp,
       b.pelvis_rotation_fp,
       b.rotation_hip_shoulder_separation_fp,
       b.max_rotation_hip_shoulder_separation,
       b.max_pelvis_rotational_velo,
       b.timing_peak_torso_to_peak_pelvis_rot_velo,
       b.torso_rotation_min,
       b.lead_knee_extension_angular_velo_fp,
       b.lead_knee_extension_angular_velo_br,
       b.lead_knee_extension_angular_velo_max,
       b.lead_knee_extension_from_fp_to_br,
       b.max_cog_velo_x,
       b.cog_velo_pkh,
       b.lead_grf_x_max,
       b.lead_grf_y_max,
       b.lead_grf_z_max,
       b.lead_grf_mag_max,
       b.lead_grf_angle_at_max,
       b.peak_rfd_lead,
       b.rear_grf_x_max,
       b.rear_grf_y_max,
       b.rear_grf_z_max,
       b.rear_grf_mag_max,
       b.rear_grf_angle_at_max,
       b.peak_rfd_rear
FROM poi p JOIN trial t ON t.id = p.trial_id
JOIN session s ON s.id = t.session_id JOIN pitcher pi ON pi.id = s.pitcher_id
LEFT JOIN poi_lower_body b ON b.trial_id = p.trial_id
WHERE p.pitch_type IS NOT NULL;

DROP VIEW IF EXISTS report_poi_long;
CREATE VIEW report_poi_long AS
-- The dataset (poi joined to its pitcher and lower body) is computed once, not once per metric.
WITH d AS MATERIALIZED (SELECT * FROM report_poi_dataset)
SELECT pitcher, pitch_type, 1 AS ord, 'max_shoulder_internal_rotational_velo' AS metric, 'deg/s' AS unit, max_shoulder_internal_rotational_velo AS value FROM d
UNION ALL SELECT pitcher, pitch_type, 2, 'max_elbow_extension_velo', 'deg/s', max_elbow_extension_velo FROM d
UNION ALL SELECT pitcher, pitch_type, 3, 'max_torso_rotational_velo', 'deg/s', max_torso_rotational_velo FROM d
UNION ALL SELECT pitcher, pitch_type, 4, 'max_shoulder_external_rotation', 'deg', max_shoulder_external_rotation FROM d
UNION ALL SELECT pitcher, pitch_type, 5, 'max_elbow_flexion', 'deg', max_elbow_flexion FROM d
UNION ALL SELECT pitcher, pitch_type, 6, 'max_shoulder_horizontal_abduction', 'deg', max_shoulder_horizontal_abduction FROM d
UNION ALL SELECT pitcher, pitch_type, 7, 'shoulder_abduction_fp', 'deg', shoulder_abduction_fp FROM d
UNION ALL SELECT pitcher, pitch_type, 8, 'shoulder_horizontal_abduction_fp', 'deg', shoulder_horizontal_abduction_fp FROM d
UNION ALL SELECT pitcher, pitch_type, 9, 'shoulder_external_rotation_fp', 'deg', shoulder_external_rotation_fp FROM d
UNION ALL SELECT pitcher, pitch_type, 10, 'elbow_flexion_fp', 'deg', elbow_flexion_fp FROM d
UNION ALL SELECT pitcher, pitch_type, 11, 'elbow_pronation_fp', 'deg', elbow_pronation_fp FROM d
UNION ALL SELECT pitcher, pitch_type, 12, 'torso_anterior_tilt_fp', 'deg', torso_anterior_tilt_fp FROM d
UNION ALL SELECT pitcher, pitch_type, 13, 'torso_lateral_tilt_fp', 'deg', torso_lateral_tilt_fp FROM d
UNION ALL SELECT pitcher, pitch_type, 14, 'torso_rotation_fp', 'deg', torso_rotation_fp FROM d
UNION ALL SELECT pitcher, pitch_type, 15, 'shoulder_abduction_mer', 'deg', shoulder_abduction_mer FROM d
UNION ALL SELECT pitcher, pitch_type, 16, 'shoulder_horizontal_abduction_mer', 'deg', shoulder_horizontal_abduction_mer FROM d
UNION ALL SELECT pitcher, pitch_type, 17, 'shoulder_external_rotation_mer', 'deg', shoulder_external_rotation_mer FROM d
UNION ALL SELECT pitcher, pitch_type, 18, 'elbow_flexion_mer', 'deg', elbow_flexion_mer FROM d
UNION ALL SELECT pitcher, pitch_type, 19, 'elbow_pronation_mer', 'deg', elbow_pronation_mer FROM d
UNION ALL SELECT pitcher, pitch_type, 20, 'torso_anterior_tilt_mer', 'deg', torso_anterior_tilt_mer FROM d
UNION ALL SELECT pitcher, pitch_type, 21, 'torso_lateral_tilt_mer', 'deg', torso_lateral_tilt_mer FROM d
UNION ALL SELECT pitcher, pitch_type, 22, 'torso_rotation_mer', 'deg', torso_rotation_mer FROM d
UNION ALL SELECT pitcher, pitch_type, 23, 'shoulder_abduction_br', 'deg', shoulder_abduction_br FROM d
UNION ALL SELECT pitcher, pitch_type, 24, 'shoulder_horizontal_abduction_br', 'deg', shoulder_horizontal_abduction_br FROM d
UNION ALL SELECT pitcher, pitch_type, 25, 'shoulder_external_rotation_br', 'deg', shoulder_external_rotation_br FROM d
UNION ALL SELECT pitcher, pitch_type, 26, 'elbow_flexion_br', 'deg', elbow_flexion_br FROM d
UNION ALL SELECT pitcher, pitch_type, 27, 'elbow_pronation_br', 'deg', elbow_pronation_br FROM d
UNION ALL SELECT pitcher, pitch_type, 28, 'torso_anterior_tilt_br', 'deg', torso_anterior_tilt_br FROM d
UNION ALL SELECT pitcher, pitch_type, 29, 'torso_lateral_tilt_br', 'deg', torso_lateral_tilt_br FROM d
UNION ALL SELECT pitcher, pitch_type, 30, 'torso_rotation_br', 'deg', torso_rotation_br FROM d
UNION ALL SELECT pitcher, pitch_type, 31, 'elbow_varus_moment', 'N m', elbow_varus_moment FROM d
UNION ALL SELECT pitcher, pitch_type, 32, 'shoulder_internal_rotation_moment', 'N m', shoulder_internal_rotation_moment FROM d
UNION ALL SELECT pitcher, pitch_type, 33, 'arm_slot', 'deg', arm_slot FROM d
UNION ALL SELECT pitcher, pitch_type, 34, 'shoulder_transfer_fp_br', 'J', shoulder_transfer_fp_br FROM d
UNION ALL SELECT pitcher, pitch_type, 35, 'shoulder_generation_fp_br', 'J', shoulder_generation_fp_br FROM d
UNION ALL SELECT pitcher, pitch_type, 36, 'shoulder_absorption_fp_br', 'J', shoulder_absorption_fp_br FROM d
UNION ALL SELECT pitcher, pitch_type, 37, 'elbow_transfer_fp_br', 'J', elbow_transfer_fp_br FROM d
UNION ALL SELECT pitcher, pitch_type, 38, 'elbow_generation_fp_br', 'J', elbow_generation_fp_br FROM d
UNION ALL SELECT pitcher, pitch_type, 39, 'elbow_absorption_fp_br', 'J', elbow_absorption_fp_br FROM d
UNION ALL SELECT pitcher, pitch_type, 40, 'thorax_distal_transfer_fp_br', 'J', thorax_distal_transfer_fp_br FROM d;

DROP VIEW IF EXISTS report_poi;
CREATE VIEW report_poi AS
WITH long AS MATERIALIZED (SELECT * FROM report_poi_long),
lv AS (
    SELECT l.ord, l.metric, l.metric || ' (' || l.unit || ')' AS quantity, l.pitch_type AS level,
           count(l.value) AS n, count(DISTINCT CASE WHEN l.value IS NOT NULL THEN l.pitcher END) AS n_groups,
           avg(l.value) AS mean,
           sqrt((sum(l.value * l.value) - sum(l.value) * sum(l.value) / count(l.value)) / nullif(count(l.value) - 1, 0)) AS sd
    FROM long l
    WHERE l.metric IN (SELECT x.metric FROM long x WHERE x.value IS NOT NULL)
    GROUP BY l.ord, l.metric, l.unit, l.pitch_type
),
q AS (SELECT DISTINCT ord, metric, quantity FROM lv)
SELECT lv.quantity, lv.level,
       coalesce((SELECT pt.ord FROM report_pitch_type pt WHERE pt.code = lv.level), 1000) AS level_ord,
       lv.n, lv.n_groups, lv.mean, lv.sd,
       NULL AS contrast, NULL AS estimate, NULL AS lower, NULL AS upper, NULL AS p, NULL AS p_adj, lv.ord AS row_ord
FROM lv
UNION ALL
SELECT q.quantity, NULL, NULL, NULL, NULL, NULL, NULL, c.contrast, c.estimate, c.lower, c.upper, c.p, c.p_adj, q.ord
FROM q JOIN report_compare_pair c ON c.label = 't4b_' || q.metric
ORDER BY row_ord, level_ord, level;
