-- fit_lookup.sql - a stored fit by its name (fit.label) or its id, for `pitchlab fit
-- --compare NAME1 NAME2` (src/fit/fit.c): the view, the formula and the weights column to refit
-- with.  A name given to several fits means the newest of them.
SELECT id, label, view_name, formula, weights FROM fit
WHERE label = ?1 OR CAST(id AS TEXT) = ?1
ORDER BY (label = ?1) DESC, id DESC
LIMIT 1;
