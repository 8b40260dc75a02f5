-- title: Table 5. Peak muscle-element moments by pitch type
-- compare: t5_biceps | pitch_dataset | peak_biceps_elbow_flexion_nm | pitch_type | pitcher
-- compare: t5_triceps | pitch_dataset | peak_triceps_elbow_flexion_nm | pitch_type | pitcher
-- compare: t5_deltoid | pitch_dataset | peak_deltoid_gh_abduction_nm | pitch_type | pitcher
-- compare: t5_pectoralis | pitch_dataset | peak_pectoralis_major_gh_horizontal_abduction_nm | pitch_type | pitcher
-- compare: t5_infraspinatus | pitch_dataset | peak_infraspinatus_gh_rotation_nm | pitch_type | pitcher
-- note: The signed moment of largest magnitude of each element about the coordinate it
-- note: mainly moves, over the pitch cycle (Lagrangian model); mean +/- SD over pitches and
-- note: the mixed-model contrast's p (dissertation Table 22).
--
-- report_muscle_ff_cb: muscle, coordinate, pitch_type, pitches, moment_nm_mean,
-- moment_nm_sd, contrast and p on the first level's row.
DROP VIEW IF EXISTS report_muscle_ff_cb;
CREATE VIEW report_muscle_ff_cb AS
WITH fits AS (
    SELECT 1 AS ord, 'biceps' AS muscle, 'elbow flexion' AS coordinate, (SELECT max(id) FROM fit WHERE label = 't5_biceps') AS id
    UNION ALL SELECT 2, 'triceps', 'elbow flexion', (SELECT max(id) FROM fit WHERE label = 't5_triceps')
    UNION ALL SELECT 3, 'deltoid', 'GH abduction', (SELECT max(id) FROM fit WHERE label = 't5_deltoid')
    UNION ALL SELECT 4, 'pectoralis major', 'GH horizontal abduction', (SELECT max(id) FROM fit WHERE label = 't5_pectoralis')
    UNION ALL SELECT 5, 'infraspinatus', 'GH rotation', (SELECT max(id) FROM fit WHERE label = 't5_infraspinatus')
)
SELECT f.muscle, f.coordinate, s.level AS pitch_type, s.n_obs AS pitches, s.mean AS moment_nm_mean, s.sd AS moment_nm_sd,
       CASE WHEN s.ord = (SELECT min(x.ord) FROM fit_level_summary x WHERE x.fit_id = f.id)
            THEN (SELECT contrast FROM fit_pairwise p WHERE p.fit_id = f.id AND p.method = 'satterthwaite' ORDER BY p.contrast NOT IN ('CB - FF', 'FF - CB'), p.ord LIMIT 1) END AS contrast,
       CASE WHEN s.ord = (SELECT min(x.ord) FROM fit_level_summary x WHERE x.fit_id = f.id)
            THEN (SELECT CASE WHEN (SELECT count(*) FROM fit_level_summary x WHERE x.fit_id = f.id) > 2 THEN p.p_tukey ELSE p.p_value END
                  FROM fit_pairwise p WHERE p.fit_id = f.id AND p.method = 'satterthwaite' ORDER BY p.contrast NOT IN ('CB - FF', 'FF - CB'), p.ord LIMIT 1) END AS p
FROM fits f JOIN fit_level_summary s ON s.fit_id = f.id
ORDER BY f.ord, s.ord;
