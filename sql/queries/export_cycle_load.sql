-- export_cycle_load.sql - the pitch-cycle joint loads of trial ?1 under model ?2 for
-- `pitchlab export --cycle` (MODEL.md 4b; 007_loads.sql names the 36 components: N, N m, the
-- distal and the proximal segment's axes), then the field's five names for some of them as
-- the full-rate export carries them (src/compute/compute_dyn.c): every column flows through
-- under its own name.
SELECT l.*,
       l.elbow_moment_x_nm AS elbow_varus_moment_nm,
       l.elbow_force_z_n AS elbow_compressive_force_n,
       l.shoulder_force_z_n AS shoulder_compressive_force_n,
       l.shoulder_force_x_n AS shoulder_anterior_force_n,
       l.shoulder_moment_z_nm AS shoulder_internal_rotation_moment_nm
FROM cycle_load l WHERE l.trial_id = ?1 AND l.model = ?2 ORDER BY l.point;
