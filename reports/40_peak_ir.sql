-- title: Table 4. Peak GH internal-rotation moment by pitch type
-- compare: t4_net | pitch_dataset | peak_gh_ir_net_nm | pitch_type | pitcher
-- compare: t4_drive | pitch_dataset | peak_gh_ir_drive_nm | pitch_type | pitcher
-- compare: t4_newton | pitch_dataset | newton_peak_gh_ir_net_nm | pitch_type | pitcher
-- note: Mean +/- SD over pitches; p is the pairwise contrast of the mixed model
-- note: moment ~ pitch_type + (1 | pitcher) (Satterthwaite df; Tukey-adjusted when more than
-- note: two types), the layout of the dissertation's Table 21.  The last rows are published
-- note: values for context: the dissertation (Lagrangian model), Solomito et al. 2015 and
-- note: Fleisig et al. 2006 (fastball vs curveball).
--
-- report_peak_ir: source, pitch_type, pitchers, pitches, moment_nm_mean, moment_nm_sd, and
-- contrast with p (fastball vs curveball when both were thrown, else the first contrast;
-- Tukey-adjusted with more than two types; NULL on the other rows).
DROP VIEW IF EXISTS report_peak_ir;
CREATE VIEW report_peak_ir AS
WITH fits AS (
    SELECT 1 AS ord, 'pitchlab, Lagrangian net' AS source, (SELECT max(id) FROM fit WHERE label = 't4_net') AS id
    UNION ALL SELECT 2, 'pitchlab, Lagrangian with muscle elements (drive)', (SELECT max(id) FROM fit WHERE label = 't4_drive')
    UNION ALL SELECT 3, 'pitchlab, Newtonian (ball on)', (SELECT max(id) FROM fit WHERE label = 't4_newton')
),
rows AS (
    SELECT f.ord, f.source, s.level AS pitch_type, s.ord AS level_ord, s.n_groups AS pitchers, s.n_obs AS pitches,
           s.mean AS moment_nm_mean, s.sd AS moment_nm_sd,
           CASE WHEN s.ord = (SELECT min(x.ord) FROM fit_level_summary x WHERE x.fit_id = f.id) THEN (SELECT contrast FROM fit_pairwise p WHERE p.fit_id = f.id AND p.method = 'satterthwaite' ORDER BY p.contrast NOT IN ('CB - FF', 'FF - CB'), p.ord LIMIT 1) END AS contrast,
           CASE WHEN s.ord = (SELECT min(x.ord) FROM fit_level_summary x WHERE x.fit_id = f.id) THEN (SELECT CASE WHEN (SELECT count(*) FROM fit_level_summary x WHERE x.fit_id = f.id) > 2
                                                 THEN p.p_tukey ELSE p.p_value END
                                     FROM fit_pairwise p WHERE p.fit_id = f.id AND p.method = 'satterthwaite' ORDER BY p.contrast NOT IN ('CB - FF', 'FF - CB'), p.ord LIMIT 1) END AS p
    FROM fits f JOIN fit_level_summary s ON s.fit_id = f.id
    UNION ALL SELECT 10, 'dissertation (Lagrangian)', 'FF', 0, NULL, NULL, 83.5, 18.4, 'FF - CB', 0.002
    UNION ALL SELECT 10, 'dissertation (Lagrangian)', 'CB', 1, NULL, NULL, 79.4, 17.6, NULL, NULL
    UNION ALL SELECT 11, 'Solomito et al. 2015', 'FF', 0, NULL, NULL, 80.5, 15.5, NULL, NULL
    UNION ALL SELECT 11, 'Solomito et al. 2015', 'CB', 1, NULL, NULL, 76.3, 15.8, NULL, NULL
    UNION ALL SELECT 12, 'Fleisig et al. 2006', 'FF', 0, NULL, NULL, 84, 13, NULL, NULL
    UNION ALL SELECT 12, 'Fleisig et al. 2006', 'CB', 1, NULL, NULL, 81, 14, NULL, NULL
)
SELECT source, pitch_type, pitchers, pitches, moment_nm_mean, moment_nm_sd, contrast, p FROM rows ORDER BY ord, level_ord;
