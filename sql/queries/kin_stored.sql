-- kin_stored.sql - the input hash of a trial's stored kinematics, read again just before the
-- trial is computed and stored: another pitchlab working on the same database may have
-- stored it since the work list was read, and then it is not computed twice.  The status
-- tells whether a failure would replace a good result (then the file is checked first).
-- A good row stored before 016_kin_landmarks.sql (no landmarks, which the dynamics need) reads
-- as never computed.  ?1 = trial id.
SELECT CASE WHEN status = 'ok' AND landmark_note IS NULL THEN NULL ELSE input_hash END, status
FROM trial_kinematics WHERE trial_id = ?1;
