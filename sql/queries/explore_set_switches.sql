-- explore_set_switches.sql - the phase-switched laws of muscle_param_set ?1 (phase >= 1), in
-- phase order, for `pitchlab simulate --muscle-set`.
SELECT v.phase, v.phase_switch, v.k1, v.k2, v.mu
FROM muscle_param_set s
JOIN muscle_param_value v ON v.set_id = s.id
WHERE s.name = ?1 AND v.phase > 0
ORDER BY v.phase, v.muscle;
