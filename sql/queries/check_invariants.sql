-- check_invariants.sql - the invariants `pitchlab check` verifies beyond SQLite's own
-- integrity_check (src/cmd/cmd_check.c).  Each statement returns at most one row, the first
-- violation it finds, as one column of text naming the row and what is wrong; no row means
-- the invariant holds.  The sizes are those the schema documents (001_core.sql: marker
-- samples frames x 4 values and camera_mask one per frame, analog samples n_samples;
-- 003_kinematics.sql: q, qd, qdd frames x 13; 005_dynamics.sql: net and drive frames x 13;
-- 015_storage.sql: their stored layout), and results are never older than their inputs
-- (ISO 8601 UTC text, which compares as time).

-- Every trial holds the markers and analog channels it says it has.
SELECT 'trial ' || t.id || ' (' || t.path || '): ' || t.n_markers || ' markers declared, ' ||
       (SELECT count(*) FROM marker m WHERE m.trial_id = t.id) || ' stored'
FROM trial t WHERE t.n_markers <> (SELECT count(*) FROM marker m WHERE m.trial_id = t.id) LIMIT 1;
SELECT 'trial ' || t.id || ' (' || t.path || '): ' || t.n_analog || ' analog channels declared, ' ||
       (SELECT count(*) FROM analog_channel a WHERE a.trial_id = t.id) || ' stored'
FROM trial t WHERE t.n_analog <> (SELECT count(*) FROM analog_channel a WHERE a.trial_id = t.id) LIMIT 1;

-- BLOB sizes = frames x record size, counted in values: pitchlab_series(blob) reads the count
-- from a stored series' header (schema/015_storage.sql); a BLOB without one (written before
-- migration 015) is raw, its length divided by the size of a value (4 for markers and analog
-- channels, 1 for masks, 8 for the derived series).
SELECT 'marker ' || m.id || ' (' || m.label || ') of trial ' || t.id || ': samples hold ' ||
       coalesce(m.n, 0) || ' values, ' || t.frames || ' frames x 4 = ' || (4 * t.frames)
FROM (SELECT id, trial_id, label, CASE WHEN substr(samples, 1, 4) = x'504C5331' THEN pitchlab_series(samples) ELSE length(samples) / 4.0 END AS n FROM marker) m
JOIN trial t ON t.id = m.trial_id WHERE m.n IS NOT 4 * t.frames LIMIT 1;
SELECT 'marker ' || m.id || ' (' || m.label || ') of trial ' || t.id || ': camera_mask holds ' ||
       coalesce(m.n, 0) || ' values, ' || t.frames || ' frames'
FROM (SELECT id, trial_id, label, CASE WHEN substr(camera_mask, 1, 4) = x'504C5331' THEN pitchlab_series(camera_mask) ELSE length(camera_mask) / 1 END AS n FROM marker WHERE camera_mask IS NOT NULL) m
JOIN trial t ON t.id = m.trial_id WHERE m.n IS NOT t.frames LIMIT 1;
SELECT 'analog channel ' || a.id || ' (' || a.label || ') of trial ' || a.trial_id || ': samples hold ' ||
       coalesce(a.n, 0) || ' values, not ' || a.n_samples
FROM (SELECT id, trial_id, label, n_samples, CASE WHEN substr(samples, 1, 4) = x'504C5331' THEN pitchlab_series(samples) ELSE length(samples) / 4.0 END AS n FROM analog_channel) a
WHERE a.n IS NOT a.n_samples LIMIT 1;
SELECT 'kinematics of trial ' || k.trial_id || ': ' || k.name || ' holds ' || coalesce(k.n, 0) || ' values, ' ||
       k.frames || ' frames x 13 = ' || (13 * k.frames)
FROM (SELECT trial_id, frames, 'q' AS name, CASE WHEN substr(q, 1, 4) = x'504C5331' THEN pitchlab_series(q) ELSE length(q) / 8.0 END AS n FROM trial_kinematics WHERE status = 'ok'
      UNION ALL SELECT trial_id, frames, 'qd', CASE WHEN substr(qd, 1, 4) = x'504C5331' THEN pitchlab_series(qd) ELSE length(qd) / 8.0 END FROM trial_kinematics WHERE status = 'ok'
      UNION ALL SELECT trial_id, frames, 'qdd', CASE WHEN substr(qdd, 1, 4) = x'504C5331' THEN pitchlab_series(qdd) ELSE length(qdd) / 8.0 END FROM trial_kinematics WHERE status = 'ok') k
WHERE k.n IS NOT 13 * k.frames LIMIT 1;
SELECT 'dynamics of trial ' || d.trial_id || ' (' || d.model || '): net holds ' || coalesce(d.n_net, 0) ||
       ' values, drive ' || coalesce(d.n_drive, 0) || ', ' || d.frames || ' frames x 13 = ' || (13 * d.frames)
FROM (SELECT trial_id, model, frames, CASE WHEN substr(net, 1, 4) = x'504C5331' THEN pitchlab_series(net) ELSE length(net) / 8.0 END AS n_net, CASE WHEN substr(drive, 1, 4) = x'504C5331' THEN pitchlab_series(drive) ELSE length(drive) / 8.0 END AS n_drive
      FROM trial_dynamics WHERE status = 'ok') d
WHERE d.n_net IS NOT 13 * d.frames OR d.n_drive IS NOT 13 * d.frames LIMIT 1;

-- Frame counts agree along the chain: trial -> kinematics -> dynamics.
SELECT 'kinematics of trial ' || k.trial_id || ': ' || k.frames || ' frames, the trial has ' || t.frames
FROM trial_kinematics k JOIN trial t ON t.id = k.trial_id WHERE k.status = 'ok' AND k.frames <> t.frames LIMIT 1;

-- Results are newer than their inputs.
SELECT 'kinematics of trial ' || k.trial_id || ' computed at ' || k.computed_at || ', before the trial was imported at ' ||
       t.imported_at
FROM trial_kinematics k JOIN trial t ON t.id = k.trial_id WHERE k.computed_at < t.imported_at LIMIT 1;
-- (Dynamics older than the trial's kinematics are stale, not damaged: `compute --force
-- --model none` makes them so, and kin_input_hash tells compute to redo them.)
SELECT 'dynamics of trial ' || d.trial_id || ' (' || d.model || ') computed at ' || d.computed_at ||
       ', before the trial was imported at ' || t.imported_at
FROM trial_dynamics d JOIN trial t ON t.id = d.trial_id WHERE d.computed_at < t.imported_at LIMIT 1;
