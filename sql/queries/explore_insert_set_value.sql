-- explore_insert_set_value.sql - one muscle's fitted constants (NULL: not fitted).
INSERT INTO muscle_param_value (set_id, muscle, phase, phase_switch, k1, k2, mu, k1_se, k2_se, mu_se, k1_at_bound, k2_at_bound,
                                mu_at_bound)
VALUES (:set_id, :muscle, :phase, :phase_switch, :k1, :k2, :mu, :k1_se, :k2_se, :mu_se, :k1_at_bound, :k2_at_bound, :mu_at_bound);
