-- dyn_events.sql - the pitch events of trial ?1 (event, frame, pct).
SELECT event, frame, pct FROM trial_event WHERE trial_id = ?1;
