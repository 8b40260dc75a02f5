-- fit_store_summaries.sql - the statements src/fit/fit.c stores a fit's summaries with
-- (schema/012_fit_summaries.sql), after those of fit_store.sql and in the same
-- transaction, in this order: the fit's model/weights/R^2, fit_icc, fit_confint, fit_ranef,
-- fit_obs.  Their order and parameter numbers are src/fit/fit.c's interface.

UPDATE fit SET model = ?2, weights = ?3, r2_marginal = ?4, r2_conditional = ?5 WHERE id = ?1;

INSERT INTO fit_icc (fit_id, factor, icc) VALUES (?1, ?2, ?3);

INSERT INTO fit_confint (fit_id, method, ord, term, level, lower, upper) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7);

INSERT INTO fit_ranef (fit_id, ord, grp, term, level, condval, condsd) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7);

INSERT INTO fit_obs (fit_id, ord, observed, fitted, fitted_fixed, residual) VALUES (?1, ?2, ?3, ?4, ?5, ?6);
