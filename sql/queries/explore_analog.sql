-- explore_analog.sql - one analog channel of a trial by label (?1 trial, ?2 label) with the
-- trial's point rate and frames, for `pitchlab emg` and `calibrate --target emg`.
SELECT a.rate, a.n_samples, a.samples, t.point_rate, t.frames
FROM analog_channel a
JOIN trial t ON t.id = a.trial_id
WHERE a.trial_id = ?1 AND a.label = ?2
ORDER BY a.idx
LIMIT 1;
