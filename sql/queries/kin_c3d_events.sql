-- kin_c3d_events.sql - the C3D events of trial ?1 that fall inside it.
SELECT label, coalesce(context, ''), frame FROM event WHERE trial_id = ?1 AND frame IS NOT NULL ORDER BY time_s, id;
