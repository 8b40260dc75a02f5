-- title: Table 4b (lower body). OpenBiomechanics lower-body and centre-of-gravity metrics by pitch type
-- layout: compare
-- compare: t4b_stride_length | report_poi_dataset | stride_length | pitch_type | pitcher
-- compare: t4b_stride_angle | report_poi_dataset | stride_angle | pitch_type | pitcher
-- compare: t4b_pelvis_anterior_tilt_fp | report_poi_dataset | pelvis_anterior_tilt_fp | pitch_type | pitcher
-- compare: t4b_pelvis_lateral_tilt_fp | report_poi_dataset | pelvis_lateral_tilt_fp | pitch_type | pitcher
-- compare: t4b_pelvis_rotation_fp | report_poi_dataset | pelvis_rotation_fp | pitch_type | pitcher
-- compare: t4b_rotation_hip_shoulder_separation_fp | report_poi_dataset | rotation_hip_shoulder_separation_fp | pitch_type | pitcher
-- compare: t4b_max_rotation_hip_shoulder_separation | report_poi_dataset | max_rotation_hip_shoulder_separation | pitch_type | pitcher
-- compare: t4b_max_pelvis_rotational_velo | report_poi_dataset | max_pelvis_rotational_velo | pitch_type | pitcher
-- compare: t4b_timing_peak_torso_to_peak_pelvis_rot_velo | report_poi_dataset | timing_peak_torso_to_peak_pelvis_rot_velo | pitch_type | pitcher
-- compare: t4b_torso_rotation_min | report_poi_dataset | torso_rotation_min | pitch_type | pitcher
-- compare: t4b_lead_knee_extension_angular_velo_fp | report_poi_dataset | lead_knee_extension_angular_velo_fp | pitch_type | pitcher
-- compare: t4b_lead_knee_extension_angular_velo_br | report_poi_dataset | lead_knee_extension_angular_velo_br | pitch_type | pitcher
-- compare: t4b_lead_knee_extension_angular_velo_max | report_poi_dataset | lead_knee_extension_angular_velo_max | pitch_type | pitcher
-- compare: t4b_lead_knee_extension_from_fp_to_br | report_poi_dataset | lead_knee_extension_from_fp_to_br | pitch_type | pitcher
-- compare: t4b_max_cog_velo_x | report_poi_dataset | max_cog_velo_x | pitch_type | pitcher
-- compare: t4b_cog_velo_pkh | report_poi_dataset | cog_velo_pkh | pitch_type | pitcher
-- compare: t4b_lead_grf_x_max | report_poi_dataset | lead_grf_x_max | pitch_type | pitcher
-- compare: t4b_lead_grf_y_max | report_poi_dataset | lead_grf_y_max | pitch_type | pitcher
-- compare: t4b_lead_grf_z_max | report_poi_dataset | lead_grf_z_max | pitch_type | pitcher
-- compare: t4b_lead_grf_mag_max | report_poi_dataset | lead_grf_mag_max | pitch_type | pitcher
-- compare: t4b_lead_grf_angle_at_max | report_poi_dataset | lead_grf_angle_at_max | pitch_type | pitcher
-- compare: t4b_peak_rfd_lead | report_poi_dataset | peak_rfd_lead | pitch_type | pitcher
-- compare: t4b_rear_grf_x_max | report_poi_dataset | rear_grf_x_max | pitch_type | pitcher
-- compare: t4b_rear_grf_y_max | report_poi_dataset | rear_grf_y_max | pitch_type | pitcher
-- compare: t4b_rear_grf_z_max | report_poi_dataset | rear_grf_z_max | pitch_type | pitcher
-- compare: t4b_rear_grf_mag_max | report_poi_dataset | rear_grf_mag_max | pitch_type | pitcher
-- compare: t4b_rear_grf_angle_at_max | report_poi_dataset | rear_grf_angle_at_max | pitch_type | pitcher
-- compare: t4b_peak_rfd_rear | report_poi_dataset | peak_rfd_rear | pitch_type | pitcher
-- note: Mean +/- SD over pitches per pitch type (n: pitches, pitchers in parentheses) of the
-- note: lower-body columns of Driveline's OpenBiomechanics poi_metrics.csv (view poi_lower_body,
-- note: sql/poi_lower_body.sql: each definition, window and how it differs from OBP's Visual3D
-- note: model), and per metric the mixed model metric ~ pitch_type + (1 | pitcher): every
-- note: pairwise contrast (left minus right column), 95 % CI and p unadjusted and Tukey-adjusted
-- note: (Satterthwaite df). Stride length in % of height (OBP's file holds fractions); pelvis and
-- note: torso rotation 0 facing the throw (OBP's zero is side-on, about 90 deg above); the knee,
-- note: the pelvis and the centre of gravity need their markers, the forces a plate under each
-- note: foot. A metric no pitch carries has no row (its plan step is reported as not
-- note: fitted).
--
-- report_poi_lower_body_long: one row per pitch and metric of report_poi_dataset (45_poi.sql):
-- pitcher, pitch_type, ord, metric (OBP's name), unit, value.
-- report_poi_lower_body: the comparison table (layout compare; reports/report.h), as report_poi.
DROP VIEW IF EXISTS report_poi_lower_body_long;
CREATE VIEW report_poi_lower_body_long AS
-- The dataset (poi joined to its pitcher and lower body) is computed once, not once per metric.
WITH d AS MATERIALIZED (SELECT * FROM report_poi_dataset)
SELECT pitcher, pitch_type, 1 AS ord, 'stride_length' AS metric, '% height' AS unit, stride_length AS value FROM d
UNION ALL SELECT pitcher, pitch_type, 2, 'stride_angle', 'deg', stride_angle FROM d
UNION ALL SELECT pitcher, pitch_type, 3, 'pelvis_anterior_tilt_fp', 'deg', pelvis_anterior_tilt_fp FROM d
UNION ALL SELECT pitcher, pitch_type, 4, 'pelvis_lateral_tilt_fp', 'deg', pelvis_lateral_tilt_fp FROM d
UNION ALL SELECT pitcher, pitch_type, 5, 'pelvis_rotation_fp', 'deg', pelvis_rotation_fp FROM d
UNION ALL SELECT pitcher, pitch_type, 6, 'rotation_hip_shoulder_separation_fp', 'deg', rotation_hip_shoulder_separation_fp FROM d
UNION ALL SELECT pitcher, pitch_type, 7, 'max_rotation_hip_shoulder_separation', 'deg', max_rotation_hip_shoulder_separation FROM d
UNION ALL SELECT pitcher, pitch_type, 8, 'max_pelvis_rotational_velo', 'deg/s', max_pelvis_rotational_velo FROM d
UNION ALL SELECT pitcher, pitch_type, 9, 'timing_peak_torso_to_peak_pelvis_rot_velo', 's', timing_peak_torso_to_peak_pelvis_rot_velo FROM d
UNION ALL SELECT pitcher, pitch_type, 10, 'torso_rotation_min', 'deg', torso_rotation_min FROM d
UNION ALL SELECT pitcher, pitch_type, 11, 'lead_knee_extension_angular_velo_fp', 'deg/s', lead_knee_extension_angular_velo_fp FROM d
UNION ALL SELECT pitcher, pitch_type, 12, 'lead_knee_extension_angular_velo_br', 'deg/s', lead_knee_extension_angular_velo_br FROM d
UNION ALL SELECT pitcher, pitch_type, 13, 'lead_knee_extension_angular_velo_max', 'deg/s', lead_knee_extension_angular_velo_max FROM d
UNION ALL SELECT pitcher, pitch_type, 14, 'lead_knee_extension_from_fp_to_br', 'deg', lead_knee_extension_from_fp_to_br FROM d
UNION ALL SELECT pitcher, pitch_type, 15, 'max_cog_velo_x', 'm/s', max_cog_velo_x FROM d
UNION ALL SELECT pitcher, pitch_type, 16, 'cog_velo_pkh', 'm/s', cog_velo_pkh FROM d
UNION ALL SELECT pitcher, pitch_type, 17, 'lead_grf_x_max', 'N', lead_grf_x_max FROM d
UNION ALL SELECT pitcher, pitch_type, 18, 'lead_grf_y_max', 'N', lead_grf_y_max FROM d
UNION ALL SELECT pitcher, pitch_type, 19, 'lead_grf_z_max', 'N', lead_grf_z_max FROM d
UNION ALL SELECT pitcher, pitch_type, 20, 'lead_grf_mag_max', 'N', lead_grf_mag_max FROM d
UNION ALL SELECT pitcher, pitch_type, 21, 'lead_grf_angle_at_max', 'deg', lead_grf_angle_at_max FROM d
UNION ALL SELECT pitcher, pitch_type, 22, 'peak_rfd_lead', 'N/s', peak_rfd_lead FROM d
UNION ALL SELECT pitcher, pitch_type, 23, 'rear_grf_x_max', 'N', rear_grf_x_max FROM d
UNION ALL SELECT pitcher, pitch_type, 24, 'rear_grf_y_max', 'N', rear_grf_y_max FROM d
UNION ALL SELECT pitcher, pitch_type, 25, 'rear_grf_z_max', 'N', rear_grf_z_max FROM d
UNION ALL SELECT pitcher, pitch_type, 26, 'rear_grf_mag_max', 'N', rear_grf_mag_max FROM d
UNION ALL SELECT pitcher, pitch_type, 27, 'rear_grf_angle_at_max', 'deg', rear_grf_angle_at_max FROM d
UNION ALL SELECT pitcher, pitch_type, 28, 'peak_rfd_rear', 'N/s', peak_rfd_rear FROM d;

DROP VIEW IF EXISTS report_poi_lower_body;
CREATE VIEW report_poi_lower_body AS
WITH long AS MATERIALIZED (SELECT * FROM report_poi_lower_body_long),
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
