-- explore_muscle_set.sql - the base-law constants (phase 0) of muscle_param_set ?1 (one row
-- per muscle; one row with NULL muscle for a set without values), for compute_dyn.c.
SELECT s.units, v.muscle, v.k1, v.k2, v.mu
FROM muscle_param_set s
LEFT JOIN muscle_param_value v ON v.set_id = s.id AND v.phase = 0
WHERE s.name = ?1
ORDER BY v.muscle;
