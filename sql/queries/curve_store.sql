-- curve_store.sql - the statements `pitchlab curve` (src/fit/fit_curve.c) stores a run with, in
-- this order: curve, curve_point, curve_cluster.  src/fit/fit_curve.c prepares them one after the
-- other, so their order and parameter numbers are its interface; it runs them in one
-- transaction.

INSERT INTO curve (label, view_name, outcome, formula, factor, level_a, level_b, contrast, n_points, n_curves,
                   n_rows, n_dropped, reml, alpha, two_tailed, fwhm, fwhm_pct, n_curves_fwhm, df_rft,
                   threshold_rft, perm_block, n_perm, seed, threshold_perm, options, pitchlab_version, created_at)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22,
        ?23, ?24, ?25, ?26, ?27);

INSERT INTO curve_point (curve_id, point, pct, n_used, estimate, std_error, df, t_value, p_value, converged,
                         singular, n_a, mean_a, sd_a, n_b, mean_b, sd_b)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17);

INSERT INTO curve_cluster (curve_id, method, ord, sign, start_pct, end_pct, extent_pct, extent_resels, height, p_value)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10);
