-- dyn_stored.sql - the input hash of the stored dynamics of trial ?1 under model ?2.
SELECT input_hash FROM trial_dynamics WHERE trial_id = ?1 AND model = ?2;
