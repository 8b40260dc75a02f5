-- fit_store.sql - the statements the statistics stage (src/fit/fit.c) stores a fit with, in this
-- order: fit, fit_group, fit_fixef, fit_varcomp, fit_anova, fit_emmeans, fit_pairwise,
-- fit_level_summary.  src/fit/fit.c prepares them one after the other, so their order and their
-- parameter numbers are its interface; it runs them inside one transaction.

INSERT INTO fit (label, kind, view_name, formula, options, data_hash, n_used, n_dropped, reml, ddf_method,
                 sigma, loglik, reml_crit, deviance_ml, aic, bic, loglik_df, converged, singular, optimizer,
                 optimizer_message, iterations, evaluations, max_grad, pitchlab_version, created_at)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20,
        ?21, ?22, ?23, ?24, ?25, ?26);

INSERT INTO fit_group (fit_id, factor, nlevels) VALUES (?1, ?2, ?3);

INSERT INTO fit_fixef (fit_id, method, ord, term, estimate, std_error, df, t_value, p_value)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9);

INSERT INTO fit_varcomp (fit_id, ord, grp, var1, var2, vcov, sdcor) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7);

INSERT INTO fit_anova (fit_id, method, ord, term, sum_sq, mean_sq, num_df, den_df, f_value, p_value)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10);

INSERT INTO fit_emmeans (fit_id, method, factor, ord, level, emmean, std_error, df, lower_cl, upper_cl,
                         t_value, p_value)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12);

INSERT INTO fit_pairwise (fit_id, method, factor, ord, contrast, estimate, std_error, df, t_value, p_value,
                          p_tukey, lower_cl, upper_cl, lower_cl_tukey, upper_cl_tukey)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15);

INSERT INTO fit_level_summary (fit_id, factor, ord, level, n_groups, n_obs, mean, sd)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8);
